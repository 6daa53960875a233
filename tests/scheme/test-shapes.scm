;;; SPDX-License-Identifier: Apache-2.0
;;; Peg cross-sections from scripts: target-point and shape-info on library names and shape expressions, and bad shapes.
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check))

(define (vx v) (vector-ref v 0))
(define (vy v) (vector-ref v 1))
(define (has text needle) (and (string? text) (string-contains text needle) #t))

;; The library's isosceles triangle (base 30, height 55 mm): its 30.5 deg apex, straight up from the centroid.
(let ((t (target-point 'triangle)))
  (check-close "triangle: apex angle" 30.51 (assq-ref t 'interior-angle) 0.01)
  (check-close "triangle: apex x" 0 (vx (assq-ref t 'point)) 1e-9)
  (check-close "triangle: apex y, 2/3 of the height above the centroid" (* 55 2/3) (vy (assq-ref t 'point)) 1e-9)
  (check-close "triangle: direction up" 1 (vy (assq-ref t 'direction)) 1e-12)
  (check-close "triangle: a corner has no radius" 0 (assq-ref t 'radius-of-curvature) 0)
  (check-equal "triangle: reason" "vertex 2 has the smallest interior angle (30.5 deg)" (assq-ref t 'reason))
  (check-equal "triangle: needs orientation" #t (assq-ref t 'needs-orientation))
  (check-equal "triangle: vertex" 2 (assq-ref t 'vertex))
  (check-equal "triangle: one candidate" 1 (assq-ref t 'candidates)))

;; Round: any point will do, and the peg need not be turned. Names as strings work too.
(let ((t (target-point "round")))
  (check-equal "round: no orientation" #f (assq-ref t 'needs-orientation))
  (check-true "round: reason" (has (assq-ref t 'reason) "no orientation needed"))
  (check-close "round: the +x point" 12.5 (vx (assq-ref t 'point)) 1e-9)
  (check-close "round: radius of curvature" 12.5 (assq-ref t 'radius-of-curvature) 1e-9)
  (check-close "round: smooth" 180 (assq-ref t 'interior-angle) 1e-9)
  (check-equal "round: no vertex" #f (assq-ref t 'vertex)))

;; The ellipse: the +x end of its major axis, radius of curvature b^2/a = 15^2/25 mm.
(let ((t (target-point 'ellipse)))
  (check-close "ellipse: radius of curvature" 9 (assq-ref t 'radius-of-curvature) 1e-9)
  (check-close "ellipse: point x" 25 (vx (assq-ref t 'point)) 1e-9)
  (check-close "ellipse: point y" 0 (vy (assq-ref t 'point)) 1e-9)
  (check-equal "ellipse: both ends tie" 2 (assq-ref t 'candidates))
  (check-equal "ellipse: a symmetric tie" #t (assq-ref t 'symmetric-tie)))

;; The D: a 90 deg corner of its flat side beats its arc.
(let ((t (target-point 'd)))
  (check-close "d: a right angle" 90 (assq-ref t 'interior-angle) 1e-9)
  (check-close "d: the left corner" -20 (vx (assq-ref t 'point)) 1e-9)
  (check-true "d: below the centroid" (< (vy (assq-ref t 'point)) 0))
  (check-true "d: reason" (has (assq-ref t 'reason) "a corner beats the arc (radius of curvature 20 mm)"))
  (check-equal "d: vertex 0" 0 (assq-ref t 'vertex)))

;; Shape expressions as lists, with list or vector vertices and any real numbers, or as strings.
(let ((t (target-point '(polygon (0 0) (50 0) (25 40)))))
  ;; Base angles atan(40/25) = 58 deg tie (a mirror pair); the left one comes first counter-clockwise from +x.
  (check-close "polygon: base angle" 57.99 (assq-ref t 'interior-angle) 0.01)
  (check-close "polygon: left base corner x" -25 (vx (assq-ref t 'point)) 1e-9)
  (check-close "polygon: left base corner y" -40/3 (vy (assq-ref t 'point)) 1e-9)
  (check-equal "polygon: two candidates" 2 (assq-ref t 'candidates)))
(let ((t (target-point '(polygon #(0 0) #(40 0) #(0 40)))))
  (check-close "vector vertices: a 45 deg corner, not the right angle" 45 (assq-ref t 'interior-angle) 1e-9))
(let ((t (target-point '(polygon (0 0) (81/2 0) (0 40.5)))))
  (check-close "exact rationals" 45 (assq-ref t 'interior-angle) 1e-9))
(let ((t (target-point "(rectangle 50 25)")))
  (check-close "string expression: rectangle corner x" 25 (vx (assq-ref t 'point)) 1e-9)
  (check-close "string expression: rectangle corner y" 12.5 (vy (assq-ref t 'point)) 1e-9))
(check-close "a kite's nose" 53.13 (assq-ref (target-point '(polygon (0 -10) (20 0) (0 10) (-5 0))) 'interior-angle) 0.01)

;; Properties.
(let ((i (shape-info 'square)))
  (check-close "square: area" 1600 (assq-ref i 'area) 1e-9)
  (check-close "square: min-width" 40 (assq-ref i 'min-width) 1e-9)
  (check-close "square: inscribed radius" 20 (assq-ref i 'inscribed-radius) 1e-6)
  (check-close "square: circumradius" (sqrt 800) (assq-ref i 'circumradius) 1e-9)
  (check-close "square: symmetry" 90 (assq-ref i 'symmetry) 1e-9)
  (check-equal "square: not smooth" #f (assq-ref i 'smooth?))
  (check-equal "square: four vertices" 4 (length (assq-ref i 'outline)))
  (check-equal "square: description" "(rectangle 40 40)" (assq-ref i 'description)))
(let ((i (shape-info "round")))
  (check-close "round: area" (* 3.141592653589793 12.5 12.5) (assq-ref i 'area) 1e-9)
  (check-close "round: symmetry" 0 (assq-ref i 'symmetry) 0)
  (check-equal "round: smooth" #t (assq-ref i 'smooth?))
  (check-equal "round: 64 outline points" 64 (length (assq-ref i 'outline))))
(let ((i (shape-info '(d 40 50))))
  (check-close "d: area" (+ 1200 (* 3.141592653589793 200)) (assq-ref i 'area) 1e-9)
  (check-close "d: min-width" 40 (assq-ref i 'min-width) 1e-9)
  (check-close "d: mirror symmetry only" 360 (assq-ref i 'symmetry) 1e-9)
  (check-equal "d: not smooth" #f (assq-ref i 'smooth?))
  (check-close "d: centroid below the box's centre" -1.928 (vy (assq-ref i 'centroid)) 1e-3)
  (check-close "d: the first outline point is the left corner" -20 (vx (car (assq-ref i 'outline))) 1e-9))
(let ((i (shape-info '(polygon (0 0) (30 0) (0 40)))))
  (check-close "polygon: centroid x" 10 (vx (assq-ref i 'centroid)) 1e-9)
  (check-close "polygon: inscribed radius" 10 (assq-ref i 'inscribed-radius) 1e-6))

;; Bad shapes: key bad-shape and a message that says what is wrong.
(check-error "self-intersecting" 'bad-shape
             (lambda () (target-point '(polygon (0 0) (40 0) (0 40) (40 40)))) "target-point" "edges 1 and 3 cross")
;; A non-convex polygon is a shape; its target point is a corner of its convex hull, never the re-entrant one.
(let ((t (target-point '(polygon (0 0) (40 0) (20 5) (40 40) (0 40)))))
  (check-true "non-convex: the target point is not the re-entrant vertex 2" (not (eqv? (assq-ref t 'vertex) 2)))
  (check-true "non-convex: its interior angle is under 180 deg" (< (assq-ref t 'interior-angle) 180)))
(check-error "collinear" 'bad-shape (lambda () (target-point '(polygon (0 0) (10 0) (20 0)))) "collinear")
(check-error "clockwise" 'bad-shape (lambda () (shape-info '(polygon (0 0) (0 10) (10 0)))) "shape-info" "clockwise")
(check-error "unknown name" 'bad-shape (lambda () (target-point 'banana)) "unknown peg 'banana'")
(check-error "unknown shape" 'bad-shape (lambda () (target-point '(star 5 40))) "unknown shape 'star'")
(check-error "not a shape" 'bad-shape (lambda () (target-point 42)) "argument 1" "42")
(check-error "a string where a number goes" 'bad-shape (lambda () (target-point '(circle "25"))) "unexpected")
(check-error "missing size" 'bad-shape (lambda () (shape-info '(d 40))) "d: height")
(check-error "D too short" 'bad-shape (lambda () (shape-info '(d 40 10))) "d.height")
(check-error "negative size" 'bad-shape (lambda () (target-point '(circle -5))) "circle.diameter")
(check-error "infinite size" 'bad-shape (lambda () (target-point (list 'circle (/ 1. 0.)))) "not finite")
(check-error "no usable target point" 'bad-shape (lambda () (target-point '(regular 400 50))) "no usable target point")
(check-equal "a nearly round polygon still has its properties" 400 (length (assq-ref (shape-info '(regular 400 50)) 'outline)))

;; Documented.
(for-each (lambda (name)
            (check-true (format #f "~a has a docstring" name)
                        (procedure-documentation (module-ref (resolve-interface '(armmon core)) name))))
          '(target-point shape-info))

(check-summary)

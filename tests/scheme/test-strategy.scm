;;; SPDX-License-Identifier: Apache-2.0
;;; The oriented-insertion strategy (scheme/armmon/strategy.scm), stage by stage, in one cell.
;;;   armmon run --peg SHAPE [--timing T] [--seed S] tests/scheme/test-strategy.scm SHAPE
;;; Each stage runs alone and is checked against ground truth (read here, after the stage returned: the strategy
;;; never reads it) and its self-check; then the errors a bad shape or clearance raise.
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon strategy) (armmon truth))

(define args (cddr (command-line)))
(define shape-text (if (null? args) "square" (car args)))
(define shape (if (char=? (string-ref shape-text 0) #\() (with-input-from-string shape-text read) shape-text))
(define plan (strategy-plan shape))
(define (vref v i) (vector-ref v i))

;; The plan follows from the shape: the shift covers the target point's error inside its corner.
(let* ((alpha (plan-ref plan 'interior-angle))
       (s (plan-ref plan 'shift)))
  (check-true "plan: the shift at least covers the target point's error"
              (>= (* s (sin (* (/ (min alpha 180) 2) (/ 3.141592653589793 180)))) (plan-ref plan 'target-error)))
  (check-true "plan: a tilt between 3 and 25 degrees" (< 3 (plan-ref plan 'tilt) 25))
  (check-true "plan: stable gains (gain*K*delay <= 0.5 along the pressed axis)"
              (<= (* (plan-ref plan 'gain-z) (vector-ref (assq-ref (cell-info) 'stiffness) 2) (plan-ref plan 'delay)) 0.5001)))

;; The speeds a fast loop allows are bounded by what the cell's parts allow (docs/strategy.md): each within half
;; the ALTER port's step guard, and the insertion's start rings the payload (mass m on the axial spring K) by
;; v sqrt(K m) at most half the bottom's force, so a start never reads as the bottom.
(let* ((info (cell-info))
       (guard (assq-ref info 'alter-step-limit))
       (k-axial (* 1000 (vector-ref (assq-ref info 'stiffness) 2)))     ; N/m
       (ring (lambda (v) (* (/ v 1000) (sqrt (* k-axial (assq-ref info 'payload-mass)))))))
  (check-true "plan: every speed within half the ALTER step guard"
              (and (<= (plan-ref plan 'v-approach) (* 0.5001 (vector-ref guard 2)))
                   (<= (plan-ref plan 'v-insert) (* 0.5001 (vector-ref guard 2)))
                   (<= (plan-ref plan 'v-corner) (* 0.5001 (vector-ref guard 0)))
                   (<= (max (plan-ref plan 'v-rotate) (plan-ref plan 'v-rotate-clear)) (* 0.5001 (vector-ref guard 4)))))
  (check-true (format #f "plan: the insertion's start rings ~,1f N, at most half its ~a N stop"
                      (ring (plan-ref plan 'v-insert)) (plan-ref plan 'insert-force))
              (<= (ring (plan-ref plan 'v-insert)) (* 0.5001 (plan-ref plan 'insert-force))))
  (check-true "plan: part 2 turns no slower while its far side is clear"
              (>= (plan-ref plan 'v-rotate-clear) (plan-ref plan 'v-rotate))))

;; The yaw the clearance allows, from the outline: a square turns until its corners (half a side along each edge
;; from the centroid's foot) meet the walls, a hexagon's corners are half an edge along, an ellipse's lever is a - b.
;; A section that is not centrally symmetric turns farther about another point than about its centroid: a half
;; disc of radius R turned about q on its flat side, x from the arc's centre, moves its arc into the wall by |x|
;; and its flat side's far end by R + x, so it turns farthest about x = -R/2, on a lever of R/2 (about its
;; centroid the flat side's end, R along, would allow half that).
(let ((allowed (lambda (s c) (plan-ref (strategy-plan s #:clearance c) 'allowed-yaw)))
      (deg (lambda (c lever) (* (/ 180 3.141592653589793) (atan c lever)))))
  (check-close "allowed yaw: square 40 mm" (deg 0.25 20) (allowed 'square 0.25) 1e-6)
  (check-close "allowed yaw: hexagon of radius 25 mm" (deg 0.25 12.5) (allowed 'hexagon 0.25) 1e-6)
  (check-close "allowed yaw: ellipse 50 x 30 mm (lever a - b)" (deg 0.05 10) (allowed 'ellipse 0.05) 0.02)
  (check-close "allowed yaw: a kite (its long edges' far ends)" (deg 0.25 (/ 1600 (sqrt 2000)))
               (allowed '(polygon (0 -40) (20 0) (0 40) (-20 0)) 0.25) 1e-6)
  (check-close "allowed yaw: a half disc of radius 20 mm (lever R/2, about a point off its centroid)" (deg 0.25 10)
               (plan-ref (strategy-plan '(d 40 20) #:clearance 0.25 #:vision-error '(1 1)) 'allowed-yaw) 1e-6))

(define hole (locate-hole))
(define (target-point-in-hole plan)
  (let ((p (plan-ref plan 'target-point))) (point-in-hole (vector (vref p 0) (vref p 1) 0))))
;; The truth after a stage, beside its result (the stage results carry no truth).
(define (with-truth r) (append r (truth-summary)))

;; Approach: the target point ends inside the true hole's outline, below the top face, on a force stop.
(define a (with-truth (approach plan hole)))
(define (corner-distance)
  (let ((tp (target-point-in-hole plan)) (p (plan-ref plan 'target-point)))
    (sqrt (+ (expt (- (vref tp 0) (vref p 0)) 2) (expt (- (vref tp 1) (vref p 1)) 2)))))
(define distance-after-approach (corner-distance))
(let ((tp (target-point-in-hole plan)))
  (check-true (format #f "approach: stopped on contact, or slid down the chamfer to its goal (~a)" (assq-ref a 'reason))
              (and (assq-ref a 'ok) (memq (assq-ref a 'reason) '(force reached)) #t))
  (check-true "approach: the target point is inside the hole"
              (point-in-outline? (plan-ref plan 'outline) (vref tp 0) (vref tp 1) 0))
  (check-true (format #f "approach: its self-check agrees (target point ~,2f mm below the estimate's top face)"
                      (assq-ref a 'target-depth))
              (and (assq-ref a 'ok) (>= (assq-ref a 'target-depth) (plan-ref plan 'approach-depth))))
  (check-close "approach: the arm's target depth is the true one" (vref tp 2) (assq-ref a 'target-depth) 0.3)
  (check-true (format #f "approach: the target point dipped below the top face (~,2f mm)" (vref tp 2)) (> (vref tp 2) 0.5)))

;; Orientation, part 1: the push stops on force along the travel, with the target point driven toward its
;; corner (measured: it ends against one wall a few mm short of the corner, docs/strategy.md) and the yaw no
;; worse than the vision's bound. The yaw is corrected in part 2, not here (measured; docs/strategy.md).
(define o1 (with-truth (orient-1 plan hole)))
(let ((d (corner-distance)))
  (check-equal "orient-1: ended on the corner's force" 'force (assq-ref o1 'reason))
  (check-equal "orient-1: along the travel" 0 (assq-ref o1 'axis))
  (check-true (format #f "orient-1: target point closer to its corner (~,2f mm, was ~,2f)" d distance-after-approach)
              (< d distance-after-approach))
  ;; Measured (docs/results.md): part 1 may turn the peg by up to about a degree either way.
  (check-true (format #f "orient-1: yaw within 1.5 deg of the approach's (~,2f, was ~,2f deg)" (assq-ref o1 'yaw) (assq-ref a 'yaw))
              (< (abs (assq-ref o1 'yaw)) (+ (abs (assq-ref a 'yaw)) 1.5))))

;; Orientation, part 2: upright, and tilt and yaw within what the clearance allows.
(define o2 (with-truth (orient-2 plan hole)))
(check-equal "orient-2: ended on its rotation constraint" 'constraint (assq-ref o2 'reason))
(check-true (format #f "orient-2: yaw ~,3f within the clearance's ~,3f deg" (assq-ref o2 'yaw) (plan-ref plan 'allowed-yaw))
            (<= (abs (assq-ref o2 'yaw)) (* 1.05 (plan-ref plan 'allowed-yaw))))
(check-true (format #f "orient-2: tilt ~,2f under 2 deg" (assq-ref o2 'tilt)) (< (assq-ref o2 'tilt) 2))
(check-true (format #f "orient-2: the section is between the walls (tip ~,2f mm deep, in line at ~,2f)"
                    (assq-ref o2 'depth) (plan-ref plan 'in-line-depth))
            (> (assq-ref o2 'depth) (- (plan-ref plan 'in-line-depth) 0.5)))

;; Insertion: seated.
(define i (with-truth (insert plan hole)))
(check-equal "insert: stopped on the bottom's force" 'force (assq-ref i 'reason))
(check-true "insert: judged itself seated" (assq-ref i 'ok))
(check-close "insert: the arm's depth is the true one" (assq-ref i 'depth) (assq-ref i 'tip-depth) 0.3)
(check-true "orient-1 and orient-2 judged themselves done" (and (assq-ref o1 'ok) (assq-ref o2 'ok)))
(check-true (format #f "insert: seated within 1 mm of the bottom (depth ~,2f)" (assq-ref i 'depth))
            (> (assq-ref i 'depth) (- (plan-ref plan 'hole-depth) 1)))
(check-true (format #f "insert: tilt ~,2f under 1 deg" (assq-ref i 'tilt)) (< (assq-ref i 'tilt) 1))

;; Each stage names its result after itself: the names a trial's output, the campaigns and the drawings use.
(check-equal "stages: each result is named after its stage, in order" (map procedure-name strategy-stages)
             (map (lambda (r) (assq-ref r 'stage)) (list a o1 o2 i)))

;; Errors: each a clear message, and nothing moves.
(check-error "self-intersecting polygon" 'bad-shape
             (lambda () (strategy-plan '(polygon (0 0) (40 0) (0 40) (40 40)))) "edges 1 and 3 cross")
(check-error "degenerate polygon" 'bad-shape (lambda () (strategy-plan '(polygon (0 0) (10 0) (20 0)))) "collinear")
(check-error "no usable target point" 'bad-shape (lambda () (strategy-plan '(regular 400 50))) "no usable target point")
(check-error "clearance too small for the contact margins" 'bad-clearance
             (lambda () (strategy-plan shape #:clearance 0.01)) "contact margins")
;; A peg too small for the shift the vision error needs searches first (docs/strategy.md, "Search first"); a
;; section too small even for the search's residual error is refused (tests/scheme/test-search-plan.scm).
(check-true "a peg too small for the vision error's shift searches first"
            (plan-ref (strategy-plan '(rectangle 8 8)) 'search-first))
(check-true "oriented-insert is documented" (procedure-documentation oriented-insert))

(check-summary)

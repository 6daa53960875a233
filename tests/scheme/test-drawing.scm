;;; SPDX-License-Identifier: Apache-2.0
;;; Pegs from drawings in scripts: (peg-from-file FILE [TOLERANCE]) gives a shape expression in mm that shape-info,
;;; target-point and the strategy's plan take; bad drawings raise bad-shape naming the file.
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon strategy))

(define here (dirname (cadr (command-line))))
(define (drawing name) (string-append here "/../data/drawings/" name))
(define hex-svg (string-append here "/../../scheme/examples/parts/hex.svg"))

;; The example's SVG hexagon is the library's hexagon: the same section, to the drawing's digits.
(let ((drawn (peg-from-file hex-svg)))
  (check-equal "hex.svg: a polygon expression" 'polygon (car drawn))
  (check-equal "hex.svg: six vertices" 6 (length (cdr drawn)))
  (check-close "hex.svg: the hexagon's area" (assq-ref (shape-info 'hexagon) 'area) (assq-ref (shape-info drawn) 'area) 1e-4)
  (check-close "hex.svg: symmetry 60 deg" 60 (assq-ref (shape-info drawn) 'symmetry) 1e-6)
  (check-close "hex.svg: a 120 deg corner leads" 120 (assq-ref (target-point drawn) 'interior-angle) 1e-6)
  ;; The strategy's plan from the drawing is the library hexagon's.
  (check-close "hex.svg: the plan's shift" (plan-ref (strategy-plan 'hexagon) 'shift)
               (plan-ref (strategy-plan drawn) 'shift) 1e-4))

;; A DXF drawn in mm with bulges: a coarser tolerance gives fewer vertices, and each is in mm.
(let ((fine (peg-from-file (drawing "rounded-rectangle-bulges.dxf")))
      (coarse (peg-from-file (drawing "rounded-rectangle-bulges.dxf") 0.1)))
  (check-true "bulges: fewer vertices at 0.1 mm" (< (length coarse) (length fine)))
  (check-close "bulges: 30 mm narrowest" 30 (assq-ref (shape-info fine) 'min-width) 1e-6))
;; A DXF in inches comes out in mm.
(check-close "inches: 2 in across the corners" 25.4
             (assq-ref (shape-info (peg-from-file (drawing "hexagon-polyline-inch.dxf"))) 'circumradius) 1e-6)

;; Bad drawings: bad-shape, the file named.
(check-error "no file" 'bad-shape (lambda () (peg-from-file "no-such-part.svg")) "no-such-part.svg: cannot open it")
(check-error "no closed polyline" 'bad-shape (lambda () (peg-from-file (drawing "open-polyline.dxf")))
             "open-polyline.dxf: no closed polyline")
(check-error "crosses itself" 'bad-shape (lambda () (peg-from-file (drawing "bow-tie.dxf"))) "crosses itself")
;; A non-convex L is a peg like any other: 40 x 15 + 15 x 35 mm^2.
(check-close "l-shape.dxf: the L's area" 1125 (assq-ref (shape-info (peg-from-file (drawing "l-shape.dxf"))) 'area) 1e-6)
(check-error "not a drawing" 'bad-shape (lambda () (peg-from-file "part.step")) "not a drawing")
(check-error "tolerance" 'wrong-type-arg (lambda () (peg-from-file hex-svg -1)) "tolerance")

(check-summary)

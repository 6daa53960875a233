;;; SPDX-License-Identifier: Apache-2.0
;;; A peg from a drawing (docs/drawing.md): its section read from an SVG path or a DXF polyline, what the strategy
;;; derives from it (the target point, the plan), and one oriented insertion, scored by the truth.
;;;   armmon run --peg-file FILE [--seed S] scheme/examples/drawn-peg.scm FILE [check]
;;; e.g. FILE = scheme/examples/parts/hex.svg or scheme/examples/parts/d-part.dxf. The cell's peg is the drawing
;;; (--peg-file); FILE is read again here with (peg-from-file), and must give the same section. `check` stops
;;; after the plan. Exits 1 when the peg was not inserted, 2 on bad arguments.
(use-modules (armmon strategy) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments "armmon run --peg-file FILE [--seed S] scheme/examples/drawn-peg.scm FILE [check]"))
(unless (<= 1 (length args) 2) (usage-error "expected FILE or FILE check; got ~a arguments" (length args)))
(when (and (= (length args) 2) (not (string=? (cadr args) "check")))
  (usage-error "the second argument can only be `check`, got ~s" (cadr args)))

;; The drawing as a shape expression, '(polygon (x y) ...) in mm: curves flattened within 0.01 mm.
(define drawn (catch 'bad-shape
                (lambda () (peg-from-file (car args)))
                (lambda (key subr fmt message . rest) (usage-error "~a" (car message)))))
(define shape (cell-peg))
(unless (string=? (assq-ref (shape-info drawn) 'description) shape)  ; a drawn polygon is long: name the file only
  (usage-error "~a is not the cell's peg; give the same file to --peg-file" (car args)))

(let ((info (shape-info drawn)) (target (target-point drawn)))
  (format #t "drawing ~a: ~a vertices, area ~,1f mm^2, narrowest ~,2f mm, symmetry ~,1f deg\n" (car args)
          (length (cdr drawn)) (assq-ref info 'area) (assq-ref info 'min-width) (assq-ref info 'symmetry))
  (format #t "target point ~a mm: ~a\n" (assq-ref target 'point) (assq-ref target 'reason)))
;; The strategy derives its plan from the section as for the library's shapes.
(let ((plan (strategy-plan shape)))
  (format #t "plan: shift ~,2f mm, tilt ~,2f deg\n" (plan-ref plan 'shift) (plan-ref plan 'tilt)))
(when (= (length args) 2) (exit 0))

(define result (oriented-insert shape (locate-hole)))
(define seated (seated?))
(format #t "outcome=~a self_judged=~a failed_stage=~a time_s=~,2f\n" (if seated 'inserted 'failed)
        (assq-ref result 'outcome) (or (assq-ref result 'failed-stage) "-") (assq-ref result 'time))
(finish-example (and seated (eq? (assq-ref result 'outcome) 'inserted)) "the drawn peg was not inserted")

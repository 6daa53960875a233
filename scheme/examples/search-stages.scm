;;; SPDX-License-Identifier: Apache-2.0
;;; Search when vision is not enough (docs/strategy.md, "Search first"), stage by stage: one trial of
;;; oriented-insert printing where the peg is after each stage, the search's among them; the data behind the
;;; search's drawings in docs/strategy.md (tools/strategy_figures.py --strategy search, which also reads the run's
;;; trace for the search's path).
;;;   armmon run --peg SHAPE --vision-error MM,DEG [--timing T] [--seed S] [--trace FILE]
;;;              scheme/examples/search-stages.scm [MM DEG]
;;; MM DEG: the vision error the strategy assumes (default 25.4 mm, four times the paper's, and 5 degrees). Exits 1
;;; when the peg was not inserted (by the strategy's judgement or the truth's). Prints, in mm and in the TRUE hole
;;; frame (ground truth, for the reader; z into the hole), the lines of strategy-stages.scm (outline, target,
;;; estimate, title, stage), and:
;;;   hole R00 R01 R02 X  R10 R11 R12 Y  R20 R21 R22 Z   the true hole frame in W (for the trace's tool positions)
;;;   found X Y                  after the search: where it moved the estimate (mm in the estimate's frame)
;;;   result OUTCOME SELF-JUDGED
(use-modules (armmon strategy) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments "armmon run --peg SHAPE --vision-error MM,DEG scheme/examples/search-stages.scm [MM DEG]"))
(unless (memv (length args) '(0 2)) (usage-error "expected no arguments or MM DEG; got ~a" (length args)))
(define vision (if (= (length args) 2)
                   (list (number-argument (car args) "MM") (number-argument (cadr args) "DEG"))
                   '(25.4 5)))
(define shape (example-shape #f))
(define plan (strategy-plan shape #:vision-error vision))
(define hole (locate-hole))

(define (numbers . xs) (string-join (map (lambda (x) (format #f "~,4f" x)) xs) " "))
(define (v v i) (vector-ref v i))
(define (matrix X) (string-join (map (lambda (i) (numbers (v (v X i) 0) (v (v X i) 1) (v (v X i) 2) (v (v X i) 3))) '(0 1 2)) "  "))

(format #t "outline ~a\n"
        (string-join (map (lambda (p) (numbers (v p 0) (v p 1))) (plan-ref plan 'outline)) " "))
(let ((p (plan-ref plan 'target-point)) (d (plan-ref plan 'direction)))
  (format #t "target ~a direction ~a clearance ~a depth ~a peg-length ~a hole-chamfer ~a\n"
          (numbers (v p 0) (v p 1)) (numbers (v d 0) (v d 1))
          (numbers (plan-ref plan 'clearance)) (numbers (plan-ref plan 'hole-depth))
          (numbers (assq-ref (cell-info) 'peg-length)) (numbers (assq-ref (cell-info) 'hole-chamfer))))
(let* ((E (pose* (pose-inverse (hole-pose)) hole)) (xyz (pose-position E)))
  (format #t "estimate ~a\n" (numbers (v xyz 0) (v xyz 1) (vector-ref (pose-angles E) 2))))
(format #t "hole ~a\n" (matrix (hole-pose)))
(for-each (lambda (stage)
            (let ((doc (procedure-documentation stage)))
              (format #t "title ~a ~a\n" (procedure-name stage) (substring doc 0 (string-index doc #\:)))))
          strategy-stages)
(format #t "title search The search\n")

(define (print-stage r)
  (let* ((X (assq-ref (peg-in-hole) 'pose)) (row (lambda (i) (v X i))))
    (format #t "stage ~a ~a ~a ~a  ~a  ~a\n" (assq-ref r 'stage) (assq-ref r 'reason) (if (assq-ref r 'ok) 1 0)
            (numbers (sim-time))
            (numbers (v (row 0) 3) (v (row 1) 3) (v (row 2) 3))
            (string-join (map (lambda (i) (numbers (v (row i) 0) (v (row i) 1) (v (row i) 2))) '(0 1 2)) " "))
    (when (and (eq? (assq-ref r 'stage) 'search) (assq-ref r 'offset))
      (format #t "found ~a\n" (numbers (v (assq-ref r 'offset) 0) (v (assq-ref r 'offset) 1))))
    '()))

(define result (oriented-insert shape hole #:vision-error vision #:observe print-stage))
(define seated (seated?))
(format #t "result ~a ~a\n" (if seated 'inserted 'failed) (assq-ref result 'outcome))
(finish-example (and seated (eq? (assq-ref result 'outcome) 'inserted)) "not inserted")

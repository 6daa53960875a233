;;; SPDX-License-Identifier: Apache-2.0
;;; A bayonet insertion, one trial: the round peg with pins into the hole with L-slots ((armmon bayonet)).
;;;   armmon run --contact exact --bayonet SPEC [--seed S] [--timing T] scheme/examples/bayonet-insert.scm [MM DEG]
;;; MM DEG are the vision error the STRATEGY assumes (default the paper's 6.35 mm and 5 degrees). Prints one line of
;;; key=value pairs: the strategy's self-judged outcome (self_judged=, from the arm's pose and the force sensor) and,
;;; read after it returned, the truth's (outcome=, (armmon truth)): locked when the tip stands at the slots' foot
;;; (within the turn's play) and the peg has turned the slot's turn (within 2.5 degrees, modulo the pins' spacing).
;;; Exits 1 when not locked (by either), 2 on bad arguments. With BAYONET_DEBUG set in the environment it also writes
;;; the strategy's whole result (every stage's) first.
(use-modules (armmon bayonet) ((armmon strategy) #:select (plan-ref)) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments "armmon run --contact exact --bayonet SPEC [--seed S] scheme/examples/bayonet-insert.scm [MM DEG]"))
(unless (memv (length args) '(0 2)) (usage-error "expected no arguments or MM DEG; got ~a" (length args)))
(unless (assq-ref (cell-info) 'bayonet) (usage-error "the cell has no bayonet: armmon run --contact exact --bayonet default ..."))
(define vision (if (= (length args) 2)
                   (list (number-argument (car args) "MM") (number-argument (cadr args) "DEG"))
                   '(6.35 5)))

(define result (bayonet-insert (locate-hole) #:vision-error vision))
(when (getenv "BAYONET_DEBUG") (write result) (newline))

;; Scoring, after the strategy returned: the truth.
(define plan (bayonet-plan #:vision-error vision))
(define truth (truth-summary))
(define X (tool-in-hole))
(define yaw (* (atan (vector-ref (vector-ref X 1) 0) (vector-ref (vector-ref X 0) 0)) (/ 180 3.141592653589793)))
(define (wrap a period) (- a (* period (round (/ a period)))))
(define yaw-off (wrap (- yaw (plan-ref plan 'turn)) (plan-ref plan 'period)))
(define depth (assq-ref truth 'depth))
(define locked (and (> depth (- (plan-ref plan 'foot-tip-depth) (- (plan-ref plan 'slot-width) (plan-ref plan 'pin-diameter)) 0.2))
                    (< (abs yaw-off) 2.5)))
(define self-judged (assq-ref result 'outcome))
(define (fmt x) (if (real? x) (format #f "~,3f" x) (format #f "~a" x)))
(format #t "outcome=~a self_judged=~a failed_stage=~a reason=~a time_s=~a depth_mm=~a yaw_deg=~a yaw_from_lock_deg=~a tilt_deg=~a stages=~a\n"
        (if locked 'locked 'failed) self-judged (or (assq-ref result 'failed-stage) "-") (or (assq-ref result 'reason) "-")
        (fmt (assq-ref result 'time)) (fmt depth) (fmt yaw) (fmt yaw-off) (fmt (assq-ref truth 'tilt))
        (string-join (map (lambda (s) (format #f "~a:~a" (assq-ref s 'stage) (if (assq-ref s 'ok) "ok" "no")))
                          (assq-ref result 'stages)) ","))
(finish-example (and locked (eq? self-judged 'locked)) "the bayonet did not lock (or the strategy's judgement disagrees)")

;;; SPDX-License-Identifier: Apache-2.0
;;; A screw-thread insertion, one trial: the threaded peg into the threaded hole ((armmon thread)).
;;;   armmon run --contact exact --thread SPEC [--seed S] [--timing T] scheme/examples/thread-insert.scm [MM DEG [check]]
;;; MM DEG are the vision error the STRATEGY assumes (default the paper's 6.35 mm and 5 degrees); `check` derives the
;;; plan and stops. Prints one line of key=value pairs: the strategy's self-judged outcome (self_judged=, from the
;;; arm's pose and joints and the force sensor) and, read after it returned, the truth's (outcome=, (armmon truth)):
;;; seated when the tip stands within a tenth of the pitch of the nominal seated depth with a tilt under 1 degree;
;;; the clicks found (or engaged=yes: the orientation left the tip on the helix), the cross-threads the strategy
;;; detected and whether it recovered, the regrasps made (docs/thread.md); the world the trial drew; and each stage
;;; as STAGE=END/TIME/-/0/CHECK, as scheme/examples/bayonet-insert.scm prints them. Exits 1 when not seated (by
;;; either), 2 on bad arguments. With THREAD_DEBUG set in the environment it also writes the strategy's whole result.
(use-modules (armmon thread) ((armmon strategy) #:select (plan-ref)) (armmon truth) (armmon example) (ice-9 format) (srfi srfi-1))

(define args (example-arguments "armmon run --contact exact --thread SPEC [--seed S] scheme/examples/thread-insert.scm [MM DEG [check]]"))
(unless (memv (length args) '(0 2 3)) (usage-error "expected no arguments, MM DEG or MM DEG check; got ~a" (length args)))
(when (and (= (length args) 3) (not (string=? (caddr args) "check")))
  (usage-error "the third argument can only be `check`, got ~s" (caddr args)))
(unless (assq-ref (cell-info) 'thread) (usage-error "the cell has no thread: armmon run --contact exact --thread default ..."))
(define vision (if (>= (length args) 2)
                   (list (number-argument (car args) "MM") (number-argument (cadr args) "DEG"))
                   '(6.35 5)))

(when (= (length args) 3)
  (let ((plan (thread-plan #:vision-error vision)))
    (format #t "plan pitch=~a turn_rate=~,3f window_deg=~,1f seat_turn_deg=~,1f click_drop_mm=~,3f torque_limit=~a\n"
            (plan-ref plan 'pitch) (plan-ref plan 'turn-rate) (plan-ref plan 'window) (plan-ref plan 'seat-turn)
            (plan-ref plan 'click-drop) (plan-ref plan 'torque-limit))
    (exit 0)))

(define result (thread-insert (locate-hole) #:vision-error vision))
(when (getenv "THREAD_DEBUG") (write result) (newline))

;; Scoring, after the strategy returned: the truth.
(define plan (thread-plan #:vision-error vision))
(define truth (truth-summary))
(define depth (assq-ref truth 'depth))
(define seated (and (< (abs (- depth (plan-ref plan 'seated-depth-nominal))) (/ (plan-ref plan 'pitch) 10))
                    (< (assq-ref truth 'tilt) 1)))
(define self-judged (assq-ref result 'outcome))
(define stages (assq-ref result 'stages))
(define (last-of name key)
  (let loop ((ss (reverse stages)))
    (cond ((null? ss) #f) ((eq? (assq-ref (car ss) 'stage) name) (assq-ref (car ss) key)) (else (loop (cdr ss))))))
(define (fmt x) (if (real? x) (format #f "~,3f" x) (format #f "~a" (if x x "-"))))
(define clicks (length (filter (lambda (s) (and (eq? (assq-ref s 'stage) 'find-start) (assq-ref s 'ok))) stages)))
;; A wind that found the tip already on the helix (the orientation turned it in): turn-in went on from there.
(define engaged (any (lambda (s) (and (eq? (assq-ref s 'stage) 'wind) (eq? (assq-ref s 'why) 'engaged))) stages))
(format #t "outcome=~a self_judged=~a failed_stage=~a reason=~a time_s=~a depth_mm=~a tilt_deg=~a torque_Nmm=~a turned_deg=~a clicks=~a click_depth_mm=~a engaged=~a cross_threads=~a recovered=~a regrasps=~a joint6_deg=~a stages=~a"
        (if seated 'seated 'failed) self-judged (or (assq-ref result 'failed-stage) "-") (or (assq-ref result 'reason) "-")
        (fmt (assq-ref result 'time)) (fmt depth) (fmt (assq-ref truth 'tilt))
        (fmt (let ((t (last-of 'turn-in 'torque))) (and t (abs t)))) (fmt (last-of 'turn-in 'turned)) clicks (fmt (last-of 'find-start 'click-depth))
        (if engaged "yes" "no") (assq-ref result 'cross-threads) (if (assq-ref result 'recovered) "yes" "no")
        (assq-ref result 'regrasps) (fmt (vector-ref (joint-angles) 5))
        (string-join (map (lambda (s) (format #f "~a:~a" (assq-ref s 'stage) (if (assq-ref s 'ok) "ok" "no"))) stages) ","))
;; The turn the approach took when the arm's moves were refused as singular ((armmon strategy)'s approach/turning);
;; only then, so that other trials' lines stay as they were.
(let ((turns (filter identity (map (lambda (s) (assq-ref s 'turned-for-singularity)) stages))))
  (when (pair? turns) (format #t " approach_turned_deg=~a" (fmt (car turns)))))
;; The world the trial drew (ground truth, after the strategy returned), as oriented-insert.scm prints it.
(format #t " lateral_mm=~a~a" (fmt (assq-ref truth 'lateral)) (drawn-world-fields))
;; Each stage as STAGE=END/TIME/YAW/DWELLS/CHECK (no yaw, no dwells: `-` and 0); a stage that ran twice (a retry)
;; is printed twice.
(for-each (lambda (s)
            (format #t " ~a=~a/~a/-/0/~a" (assq-ref s 'stage) (or (assq-ref s 'why) (assq-ref s 'reason))
                    (fmt (assq-ref s 'time)) (if (assq-ref s 'ok) "ok" "failed")))
          stages)
(newline)
(finish-example (and seated (eq? self-judged 'seated)) "the thread did not seat (or the strategy's judgement disagrees)")

;;; SPDX-License-Identifier: Apache-2.0
;;; The paper's oriented insertion (section IV) of any convex peg, one trial.
;;;   armmon run --peg SHAPE [--clearance MM] [--seed S] scheme/examples/oriented-insert.scm [SHAPE [MM DEG]]
;;;   ... SHAPE MM DEG check   only derives the plan (and reports the strategy's errors)
;;; The shape is the cell's peg (--peg); SHAPE, if given (`-` for the cell's), must be the same. MM DEG are the
;;; vision error the STRATEGY assumes (default the paper's 6.35 mm and 5 degrees); the world's own error is the
;;; cell's (--vision-error, --vision-model). The strategy's approach moves from any start (`--start home`) to a
;;; safe pose above the estimate first. Prints one line of key=value pairs; `armmon insert` reads it. Exits 1
;;; when the peg was not inserted, 2 on bad arguments.
;;;
;;; This script is the scorer: the strategy ((armmon strategy)) judges itself from the arm's pose and the force
;;; sensor (self_judged=); after it returns, the truth ((armmon truth)) gives outcome=, seated or not. A trial
;;; counts as inserted only when both say so; self-judged inserted and not seated is a false success.
(use-modules (armmon strategy) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments
              (string-append "armmon run --peg SHAPE [--clearance MM] [--seed S] "
                             "scheme/examples/oriented-insert.scm [SHAPE [MM DEG [check]]]")))
(when (or (= (length args) 2) (> (length args) 4))
  (usage-error "expected SHAPE, SHAPE MM DEG or SHAPE MM DEG check; got ~a arguments" (length args)))
(when (and (= (length args) 4) (not (string=? (list-ref args 3) "check")))
  (usage-error "the fourth argument can only be `check`, got ~s" (list-ref args 3)))
(define shape (example-shape (and (pair? args) (not (string=? (car args) "-")) (car args))))
(define vision (if (>= (length args) 3)
                   (list (number-argument (cadr args) "MM") (number-argument (caddr args) "DEG"))
                   '(6.35 5)))
(unless (and (>= (car vision) 0) (>= (cadr vision) 0)) (usage-error "MM and DEG must not be negative"))


;; `check` as a fourth argument: derive the plan (which raises the strategy's errors) and stop.
(when (and (>= (length args) 4) (string=? (list-ref args 3) "check"))
  (let ((plan (strategy-plan shape #:vision-error vision)))
    (format #t "plan ~ashift_mm=~,2f tilt_deg=~,2f v_approach=~,2f v_corner=~,2f v_rotate=~,2f v_insert=~,2f\n"
            (if (plan-ref plan 'search-first)
                (format #f "search-first search_radius_mm=~,2f search_pitch_mm=~,2f search_speed=~,2f "
                        (plan-ref plan 'search-radius) (plan-ref plan 'search-pitch) (plan-ref plan 'search-speed))
                "")
            (plan-ref plan 'shift) (plan-ref plan 'tilt) (plan-ref plan 'v-approach) (plan-ref plan 'v-corner)
            (plan-ref plan 'v-rotate) (plan-ref plan 'v-insert))
    (exit 0)))

(define hole (locate-hole))
;; The scorer watches each stage's end (for the per-stage yaw of the campaign file); the strategy never reads it.
(define result (oriented-insert shape hole #:vision-error vision #:observe (lambda (stage) (truth-summary))))
;; Scoring, after the strategy has returned: the truth.
(define truth (truth-summary))
(define seated (seated?))
(define self-judged (assq-ref result 'outcome))
(define outcome (if seated 'inserted 'failed))

(define (fmt x) (if (real? x) (format #f "~,3f" x) (format #f "~a" x)))
(format #t "outcome=~a self_judged=~a failed_stage=~a time_s=~a peak_force_N=~a depth_mm=~a tilt_deg=~a yaw_deg=~a lateral_mm=~a"
        outcome self-judged (or (assq-ref result 'failed-stage) "-")
        (fmt (assq-ref result 'time)) (fmt (assq-ref result 'peak-force)) (fmt (assq-ref truth 'depth))
        (fmt (assq-ref truth 'tilt)) (fmt (assq-ref truth 'yaw)) (fmt (assq-ref truth 'lateral)))
(format #t " attempts=~a searches=~a searches_found=~a retries=~a"
        (assq-ref result 'attempts) (length (assq-ref result 'searches))
        (length (filter identity (assq-ref result 'searches))) (length (assq-ref result 'retries)))
;; The search, if one ran: whether the plan chose it first (the vision error past the shift's reach) or it was a
;; recovery, its time (s), the way the target point went over the face (mm) and how far from where it began.
(let ((s (assq-ref result 'search)))
  (format #t " search_first=~a search_s=~a search_mm=~a search_reach_mm=~a"
          (if (plan-ref (strategy-plan shape #:vision-error vision) 'search-first) 1 0)
          (if s (fmt (assq-ref s 'time)) "-") (if s (fmt (assq-ref s 'path)) "-") (if s (fmt (assq-ref s 'farthest)) "-")))
;; The turn the approach took when the arm's moves were refused as singular ((armmon strategy)'s approach/turning);
;; only then, so that other trials' lines stay as they were.
(let ((turns (filter identity (map (lambda (s) (assq-ref s 'turned-for-singularity)) (assq-ref result 'stages)))))
  (when (pair? turns) (format #t " approach_turned_deg=~a" (fmt (car turns)))))
;; The world the trial drew (ground truth, after the strategy returned), for the per-trial campaign file.
(display (drawn-world-fields))
;; Each stage as stage=END/TIME/YAW/DWELLS/CHECK: how its last command ended, its time, the true yaw at its end
;; (the scorer's observation), its dwells and its self-check (ok or failed). Retried stages appear again.
(for-each (lambda (s)
            (format #t " ~a=~a/~a/~a/~a/~a" (assq-ref s 'stage) (assq-ref s 'reason) (fmt (assq-ref s 'time))
                    (fmt (assq-ref (or (assq-ref s 'observed) '()) 'yaw))
                    (length (assq-ref s 'dwells)) (if (assq-ref s 'ok) "ok" "failed")))
          (assq-ref result 'stages))
(newline)
(finish-example (and seated (eq? self-judged 'inserted))
                (cond ((not (eq? self-judged 'inserted))
                       (format #f "not inserted: stage ~a failed its self-check~a" (assq-ref result 'failed-stage)
                               (if seated " (a false alarm: the peg is seated)" "")))
                      (else "a false success: the strategy judged the peg inserted, and it is not seated")))

;;; SPDX-License-Identifier: Apache-2.0
;;; Search when vision is not enough (issue #15, task 2), one trial, with the plan's derivation printed first.
;;;   armmon run --peg SHAPE --vision-error MM,DEG [--seed S] [--timing T] scheme/examples/search-first.scm [MM [DEG]]
;;; MM DEG: the vision error the strategy assumes (default 25.4 mm, four times the paper's, and the paper's 5 degrees);
;;; the world's own error is the cell's (--vision-error, --vision-model). Past what the target point's shift covers
;;; the plan searches first: it prints the shift that the vision error would need and the most the section takes,
;;; the search's pitch (the capture width), radius, speed and the whole spiral's way and time, and the shift and tilt
;;; it plans for the search's residual error instead. Then one trial of `oriented-insert`, and what its search did,
;;; scored by the truth as oriented-insert.scm scores it. Exits 1 when the peg was not inserted (or the strategy
;;; judged itself wrongly), 2 on bad arguments.
;;;
;;;   armmon run --peg round --vision-error 25.4,5 --seed 7 scheme/examples/search-first.scm
(use-modules (armmon strategy) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments "armmon run --peg SHAPE --vision-error MM,DEG scheme/examples/search-first.scm [MM [DEG]]"))
(when (> (length args) 2) (usage-error "expected at most MM DEG; got ~a arguments" (length args)))
(define vision (list (if (pair? args) (number-argument (car args) "MM") 25.4)
                     (if (= (length args) 2) (number-argument (cadr args) "DEG") 5)))
(unless (and (> (car vision) 0) (>= (cadr vision) 0)) (usage-error "MM must be positive and DEG not negative"))
(define shape (example-shape #f))

(define pi 3.141592653589793)
(define plan (strategy-plan shape #:vision-error vision))
(define (p key) (plan-ref plan key))
;; What the shift would need for the vision's own error (target-shift's rule), against what the section takes.
(let* ((half (* (/ (min (p 'interior-angle) 180) 2) (/ pi 180)))
       (e (+ (car vision) (* (p 'target-radius) (sin (* (cadr vision) (/ pi 180))))))
       (needed (/ (+ e 1.5 (p 'clearance)) (sin half)))
       (most (* 0.95 (+ (p 'target-radius) (/ (p 'min-width) 2)))))
  (format #t "vision error ~a mm, ~a deg: the target point's error ~,2f mm needs a shift of ~,2f mm; the section takes ~,2f mm\n"
          (car vision) (cadr vision) e needed most))
(format #t "plan: ~a; shift ~,2f mm and tilt ~,2f deg, made for a position error of ~,2f mm\n"
        (if (p 'search-first) "search first" "no search first (the shift covers the error)")
        (p 'shift) (p 'tilt) (p 'plan-error))
(format #t "search: pitch ~,2f mm (chamfer ~,2f + clearance ~,2f), radius ~,2f mm, speed ~,2f mm/s, press ~a N\n"
        (p 'search-pitch) (p 'hole-chamfer) (p 'clearance) (p 'search-radius) (p 'search-speed) (p 'search-press))
(format #t "search: the whole spiral is ~a mm of way, ~a s at that speed\n"
        (inexact->exact (round (p 'search-path))) (inexact->exact (round (p 'search-time))))

(define result (oriented-insert shape (locate-hole) #:vision-error vision))
(define s (assq-ref result 'search))
(if s
    (format #t "search ran (~a): ~a in ~,1f s, ~,1f mm of way, ~a way points, reached ~,1f mm from where it began\n"
            (if (assq-ref s 'first) "first" "after a miss") (if (assq-ref s 'found) "found the hole" "did not find it")
            (assq-ref s 'time) (assq-ref s 'path) (assq-ref s 'points) (assq-ref s 'farthest))
    (format #t "no search ran: the approach found the hole\n"))
(define truth (truth-summary))
(define seated (seated?))
(define self-judged (assq-ref result 'outcome))
(format #t "outcome=~a self_judged=~a failed_stage=~a time_s=~,1f depth_mm=~,3f tilt_deg=~,3f yaw_deg=~,3f\n"
        (if seated 'inserted 'failed) self-judged (or (assq-ref result 'failed-stage) "-") (assq-ref result 'time)
        (assq-ref truth 'depth) (assq-ref truth 'tilt) (assq-ref truth 'yaw))
(finish-example (and seated (eq? self-judged 'inserted))
                (if (eq? self-judged 'inserted)
                    "a false success: the strategy judged the peg inserted, and it is not seated"
                    (format #f "not inserted: stage ~a failed its self-check" (assq-ref result 'failed-stage))))

;;; SPDX-License-Identifier: Apache-2.0
;;; The bayonet's strategy (scheme/armmon/bayonet.scm): its plan from the nominal cell, where seat-pins' stop puts
;;; the pins, and the wrist's limit refused before any motion.
;;;   armmon run --contact exact --bayonet default tests/scheme/test-bayonet.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon bayonet) ((armmon strategy) #:select (plan-ref)))

(define plan (bayonet-plan))
(define info (cell-info))

;; The plan follows from cell-info's bayonet (3 pins, 3 mm, 10 mm up, foot 14 mm down, 30 degrees).
(check-equal "plan: the pins' spacing" 120.0 (plan-ref plan 'period))
(check-true "plan: the pins on the top face put the tip 8.5 mm down" (< (abs (- (plan-ref plan 'face-tip-depth) 8.5)) 1e-9))
(check-true "plan: on the foot, 22.5 mm" (< (abs (- (plan-ref plan 'foot-tip-depth) 22.5)) 1e-9))
;; The search's stall (rate / gain) is under the torque stop, so a pin caught on a wall stalls instead of stopping;
;; the yaw gain is stable against the torsion spring (gain x K x delay <= 0.5).
(check-true "plan: a caught pin stalls below the torque stop"
            (< (/ (plan-ref plan 'search-rate) (plan-ref plan 'gain-yaw-pins)) (plan-ref plan 'torque-stop)))
(check-true "plan: a stable yaw gain"
            (<= (* (plan-ref plan 'gain-yaw-pins) (vector-ref (assq-ref info 'stiffness) 5) (plan-ref plan 'delay)) 0.5001))
;; A turn that meets the stop builds at most half the torque stop before the loop reacts.
(check-true "plan: the turn's overshoot is half the stop at most"
            (<= (* (plan-ref plan 'turn-rate) (plan-ref plan 'delay) (vector-ref (assq-ref info 'stiffness) 5))
                (* 0.5001 (plan-ref plan 'torque-stop))))

;; Where seat-pins' stop puts the pins, from the arm's depth alone (docs/bayonet.md, "The one failure"): seed 63's
;; stop 15.5 mm down, the pins jammed half-way down the entries, is at the entries (push-to-foot goes on), not
;; `neither`; a stop above the top face's depth or past the foot is neither.
(for-each (lambda (case)
            (check-equal (format #f "seat-verdict: ~a mm is ~a" (car case) (cadr case)) (cadr case)
                         (seat-verdict plan (car case))))
          '((8.5 on-face) (9.2 on-face) (11.0 on-edge) (12.4 on-edge) (15.5 part-way) (21.0 part-way) (22.5 on-foot)
            (6.0 neither) (25.0 neither)))

;; The wrist's joint 6 near its +266 degree stop: both turning stages refuse before moving.
(define q (joint-angles))
(define near (vector-copy q))
(vector-set! near 5 255)
(move-joints near)
(define hole (locate-hole))
(let ((r (find-entry plan hole)))
  (check-equal "find-entry: no room at the wrist" 'wrist-limit (assq-ref r 'why))
  (check-true "find-entry: judged failed" (not (assq-ref r 'ok))))
(let ((r (turn-to-stop plan hole)))
  (check-equal "turn-to-stop: no room at the wrist" 'wrist-limit (assq-ref r 'why)))
(check-true "the arm did not turn" (< (abs (- (vector-ref (joint-angles) 5) 255)) 0.5))

(check-summary)

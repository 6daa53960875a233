;;; SPDX-License-Identifier: Apache-2.0
;;; turn-to-stop counted from the entry's yaw (docs/bayonet.md, "The turn counted from the entry"): in grasp trial 27
;;; push-to-foot's press at the foot, compliant in yaw, turned the pins 3.8 degrees into the turn before it began,
;;; and the turn, counted from its own start, stopped short of the lock's angle with the pins at the lock
;;; (stop-at-wrong-angle). Here, after a trial locked, the pins are turned back to the entry, then 6 degrees the
;;; locking way (that drift, made larger), and turn-to-stop runs again: from that entry's yaw (#:entry-yaw) it
;;; ends on the torque stop with from-entry 6 degrees; without it, on the same drift, stop-at-wrong-angle.
;;;   armmon run --contact exact --bayonet default tests/scheme/test-bayonet-entry-yaw.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon bayonet) ((armmon strategy) #:select (plan-ref)) (srfi srfi-1))

(define plan (bayonet-plan))
(define r (bayonet-insert (locate-hole)))
(check-equal "the trial locked (self-judged)" 'locked (assq-ref r 'outcome))
(define hole (locate-hole))

;; The tool's yaw about the estimate's axis (degrees), from the arm's pose, as (armmon bayonet)'s tool-yaw.
(define (yaw)
  (let ((X (pose* (pose-inverse hole) (tool-pose))))
    (rad->deg (atan (vector-ref (vector-ref X 1) 0) (vector-ref (vector-ref X 0) 0)))))
(define (rad->deg a) (* a (/ 180 3.141592653589793)))

;; Turn the way SIGN under the light press, compliant laterally and along z, stiff in yaw, at the turn's rate, until
;; the torque stop or LIMIT degrees (in MCOMPLYs of at most 25). Returns why the last one ended.
(define (turn sign limit)
  (let* ((g (plan-ref plan 'gain-lateral)) (gz (plan-ref plan 'gain-z)) (rate (plan-ref plan 'turn-rate)))
    (let loop ((left limit))
      (let* ((step (min 25 left))
             (c (mcomply (vector g g gz 0 0 0) (vector 0 0 (* gz (plan-ref plan 'press)) 0 0 (* sign rate))
                         (vector 0 0 40 0 0 (plan-ref plan 'torque-stop)) (vector 0 0 0 0 0 step)
                         #:timeout (+ 10 (* 3 (/ step rate))))))
        (if (and (eq? (completion-reason c) 'constraint) (> left step))
            (loop (- left step))
            (completion-reason c))))))

;; Let the yaw go, compliant in it for 10 delays (as turn-to-stop does first): the torque a stiff turn left held
;; on a wall would read as the stop at once.
(define (let-go)
  (let ((g (plan-ref plan 'gain-lateral)) (gz (plan-ref plan 'gain-z)))
    (mcomply (vector g g gz 0 0 (plan-ref plan 'gain-yaw-pins)) (vector 0 0 (* gz (plan-ref plan 'press)) 0 0 0)
             #(0 0 0 0 0 0) #(0 0 0 0 0 25) #:timeout (* 10 (plan-ref plan 'delay)))))

;; Back from the lock to the entry (the torque the lock's stop left held let go first): the turn the other way ends
;; on the entry's far wall (the torque stop).
(define (to-entry-drifted drift)
  (let-go)
  (check-equal "turned back to the entry's wall (torque stop)" 'force (turn -1 (+ (plan-ref plan 'turn) 10)))
  (let-go)
  (let ((entry (yaw)))
    (check-equal (format #f "turned ~a degrees the locking way" drift) 'constraint (turn 1 drift))
    entry))

(define entry (to-entry-drifted 6))
(define t1 (turn-to-stop plan hole #:entry-yaw entry))
(check-equal "from the entry's yaw: the torque stop" 'torque-stop (assq-ref t1 'why))
(check-true (format #f "from-entry is the drift (~a degrees)" (assq-ref t1 'from-entry))
            (< (abs (- (or (assq-ref t1 'from-entry) 0) 6)) 0.5))
(check-true (format #f "the stop counted from the entry, within the tolerance of the lock's angle (~a)"
                    (assq-ref t1 'turned))
            (< (abs (- (assq-ref t1 'turned) (+ (plan-ref plan 'turn) (plan-ref plan 'stop-play))))
               (plan-ref plan 'stop-tolerance)))

(to-entry-drifted 6)
(define t2 (turn-to-stop plan hole))
(check-equal "from the turn's own start, the same drift: stop-at-wrong-angle" 'stop-at-wrong-angle (assq-ref t2 'why))
(check-summary)

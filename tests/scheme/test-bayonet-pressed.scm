;;; SPDX-License-Identifier: Apache-2.0
;;; turn-to-stop from pins pressed on the slots' foot harder than its force stop (docs/bayonet.md, trial 20 of the
;;; paper campaign: push-to-foot met the foot at full speed and left 41 N): the let-go eases the axial force to the
;;; press, and the turn goes on to the torque stop; before, both ended at once on the 40 N stop along z.
;;;   armmon run --contact exact --bayonet default tests/scheme/test-bayonet-pressed.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon bayonet) ((armmon strategy) #:select (plan-ref)) (srfi srfi-1))

(define plan (bayonet-plan))
(define pressed #f)
;; Once the pins stand on the foot (after push-to-foot, or after seat-pins when they fell straight in), press
;; down to 50 N (MCOMPLY's equilibrium: bias / gain), as the overshoot would leave them.
(define (press-harder r)
  (when (or (eq? (assq-ref r 'stage) 'push-to-foot)
            (and (eq? (assq-ref r 'stage) 'seat-pins) (assq-ref r 'in-entries)))
    (let* ((gz (plan-ref plan 'gain-z)))
      (mcomply (vector 0 0 gz 0 0 0) (vector 0 0 (* gz 50) 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0)
               #:timeout (* 20 (plan-ref plan 'delay)))
      (set! pressed (vector-ref (read-force) 2))))
  '())
(define r (bayonet-insert (locate-hole) #:observe press-harder))
(define turn (find (lambda (s) (eq? (assq-ref s 'stage) 'turn-to-stop)) (assq-ref r 'stages)))
(check-true (format #f "the pins pressed past the 40 N stop before the turn (~a N)" pressed)
            (and pressed (> (abs pressed) 40)))
(check-true "turn-to-stop ran" turn)
(check-equal "it ended on the torque stop" 'torque-stop (and turn (assq-ref turn 'why)))
(check-equal "the bayonet locked (self-judged)" 'locked (assq-ref r 'outcome))
(check-summary)

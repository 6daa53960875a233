;;; SPDX-License-Identifier: Apache-2.0
;;; The gripper at the Scheme face ((gripper-open!), (gripper-close!), (gripper-open?); docs/cell.md "The
;;; gripper") through the real binary: refused over the hole (the peg would drop) and when closed already; let go
;;; 8 mm into the plain hole, the sensor reads the gripper alone (the peg's weight as a push up the tool), the
;;; monitor refuses any motion but a hold or joint 6 alone, the peg slides to the bottom, and the jaws will not
;;; close on it there.
;;;   armmon run --contact exact tests/scheme/test-gripper.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon truth))

(check-equal "closed at the start" #f (gripper-open?))
(check-error "over the hole the peg would drop" 'gripper (lambda () (gripper-open!)) "would drop")
(check-equal "still closed" #f (gripper-open?))
(check-error "closing closed jaws" 'gripper (lambda () (gripper-close!)) "already closed")

(zero-sensor!)
(define in (move-straight (pose* (hole-pose) (make-pose 0 0 8 0 0 0))))
(check-equal "8 mm into the hole" 'reached (completion-reason in))
(dwell 0.3)
(define fz-closed (vector-ref (read-force) 2))
(check-true "opens" (gripper-open!))
(check-equal "open" #t (gripper-open?))
(check-error "opening open jaws" 'gripper (lambda () (gripper-open!)) "already open")
(dwell 0.05)
;; The payload's compensation takes off 1.5 kg; open, the sensor carries the gripper's 1.19 kg: the peg's 3.02 N
;; (0.308 kg of steel) read as the environment pushing up the tool's axis (negative z in the tool frame).
(define fz-open (vector-ref (read-force) 2))
(format #t "fz closed ~,3f N, open ~,3f N\n" fz-closed fz-open)
(check-close "the sensor reads the gripper alone" -3.02 (- fz-open fz-closed) 0.3)
(check-error "no straight move with the jaws open" 'gripper-open (lambda () (move-relative 0 0 -5 0 0 0)) "the gripper is open")
(check-error "no mcomply with the jaws open" 'gripper-open
             (lambda () (mcomply #(1 1 1 0 0 0) #(0 0 1 0 0 0) #(0 0 10 0 0 0) #(0 0 1 0 0 0) #:timeout 1)) "the gripper is open")
(let ((q (joint-angles)))
  (vector-set! q 4 (+ (vector-ref q 4) 1))
  (check-error "no joint move but joint 6's" 'gripper-open (lambda () (move-joints q)) "the gripper is open"))
(let ((q (joint-angles)))
  (vector-set! q 5 (- (vector-ref q 5) 30))
  (check-equal "joint 6 alone turns" 'reached (completion-reason (move-joints q))))
(dwell 0.5)
(check-true "the peg slid to the bottom, 25 mm" (> (assq-ref (truth-summary) 'depth) 24.5))
(check-error "the jaws do not close on a peg that has left them" 'gripper (lambda () (gripper-close!)) "left the jaws")
(check-equal "still open" #t (gripper-open?))
(check-summary)

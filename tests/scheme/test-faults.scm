;;; SPDX-License-Identifier: Apache-2.0
;;; A fault injected with --inject-fault stops the motion with a protective stop of its own cause, at the first
;;; controller cycle after its detection (docs/faults.md):
;;;   armmon run --pace fast --inject-fault dropout@0.5 tests/scheme/test-faults.scm sensor-dropout
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check))

(define expected (string->symbol (caddr (command-line))))
(define cycle 0.028)  ; s, the paper's ALTER period

;; Sideways at 5 mm/s in free air: only the fault can stop it before its 3 s timeout.
(define c (mcomply #(0 0 0 0 0 0) #(5 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 3))
(check-equal "a protective stop" 'protective-stop (completion-reason c))
(check-equal "its cause" expected (completion-ref c 'cause))
(check "detected after the fault" (>= (completion-ref c 'detected-at) 0.5))
(check "stopped within a cycle of the detection (plus a step and the clock's jitter)"
       (<= 0 (- (completion-ref c 'end-time) (completion-ref c 'detected-at)) (+ cycle 0.002)))
(check "the completion says what clears it" (string-contains (completion-ref c 'clear) "clear-protective-stop!"))

;; Latched: the next motion is refused and moves nothing.
(let* ((before (pose-position (tool-pose)))
       (next (move-relative 0 0 -5 0 0 0)))
  (check-equal "the next motion is refused" 'protective-stop (completion-reason next))
  (check-equal "with the latched cause" expected (completion-ref next 'cause))
  (check-close "nothing moved" (vector-ref before 2) (vector-ref (pose-position (tool-pose)) 2) 0.05))
(check-equal "clear-protective-stop! names the cause" expected (assq-ref (clear-protective-stop!) 'cause))

(check-summary)

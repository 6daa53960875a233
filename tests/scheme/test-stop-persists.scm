;;; SPDX-License-Identifier: Apache-2.0
;;; A protective stop whose cause stays (the sensor falls silent: --inject-fault dropout@S) ends the trial at the
;;; stage that met it: the back-off cannot clear the stop, so no retry runs (each would be refused at once), and
;;; the result blames that stage, not the last refused retry.
;;;   armmon run --pace fast --inject-fault dropout@40 tests/scheme/test-stop-persists.scm   (40 s: orientation part 1)
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon strategy) (srfi srfi-1))

(define shape (with-input-from-string (assq-ref (cell-info) 'peg) read))
(define r (oriented-insert shape (locate-hole)))
(define stages (assq-ref r 'stages))
(define tripped (find (lambda (s) (eq? (assq-ref s 'reason) 'protective-stop)) stages))
(check-true "a stage met the stop" tripped)
(check-equal "the trial failed" 'failed (assq-ref r 'outcome))
(check-equal "failed-stage names the stage that met the stop" (and tripped (assq-ref tripped 'stage))
             (assq-ref r 'failed-stage))
(check-equal "no retry ran: one attempt" 1 (assq-ref r 'attempts))
(check-equal "nothing retried" '() (assq-ref r 'retries))
(let ((b (last stages)))
  (check-equal "the trial's last step is the back-off" 'back-off (assq-ref b 'stage))
  (check-equal "which says the stop stays" #f (assq-ref b 'ok)))
(check-summary)

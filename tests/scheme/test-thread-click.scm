;;; SPDX-License-Identifier: Apache-2.0
;;; The click of the thread's start ((armmon thread)'s find-start), against the truth: searched for half a turn
;;; away from where the nominal model puts it, the search finds none (and the tip did not fall); searched for where
;;; the plan winds to, it finds the click: the tip truly fell, the tool's yaw in the true hole is within the search's
;;; window of the nominal start, and turning in from there seats the peg. The truth is read only to check.
;;;   armmon run --contact exact --thread default --timing ideal tests/scheme/test-thread-click.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon thread) (armmon truth) ((armmon strategy) #:select (plan-ref)) (armmon strategy-support))

(define plan (thread-plan))
(define h (locate-hole))
(define (true-depth) (assq-ref (truth-summary) 'depth))
(define (true-psi)
  (let ((X (tool-in-hole))) (rad->deg (atan (vector-ref (vector-ref X 1) 0) (vector-ref (vector-ref X 0) 0)))))
(define (wrap180 a) (- a (* 360 (round (/ a 360)))))

(define w (wind plan h))
(check-true "the wind lands on the thread's start" (assq-ref w 'ok))

;; Half a turn away: lift 1 mm over the top face, turn joint 6 by 180 degrees (towards the stroke's middle), land.
(move-straight (pose* (tool-pose) (make-pose 0 0 (- (- (tip-depth h)) 1) 0 0 0)))
(let ((q (vector-copy (joint-angles))))
  (vector-set! q 5 (+ (vector-ref q 5) (if (< (vector-ref q 5) 0) 180 -180)))
  (move-joints q))
(mcomply (vector (plan-ref plan 'gain-lateral) (plan-ref plan 'gain-lateral) 0 0 0 0) (vector 0 0 5 0 0 0)
         (vector 0 0 10 0 0 0) (vector 0 0 10 0 0 0) #:timeout 20)
(define d-away (true-depth))
(define away (find-start plan h))
(format #t "half a turn away: ~a after ~a deg; truth depth ~,3f -> ~,3f mm\n" (assq-ref away 'why)
        (assq-ref away 'turned) d-away (true-depth))
(check-equal "no click half a turn away" 'no-click (assq-ref away 'why))
(check-true "and truly no fall there" (< (- (true-depth) d-away) 0.2))

;; Where the plan winds to.
(define w2 (wind plan h))
(check-true "wound again" (assq-ref w2 'ok))
(define d-before (true-depth))
(define c (find-start plan h))
(format #t "click: ~a by ~a after ~a deg; arm ~a -> ~a mm; truth ~,3f -> ~,3f mm; yaw in the true hole ~,1f deg\n"
        (assq-ref c 'why) (assq-ref c 'by) (assq-ref c 'turned) (assq-ref c 'plateau) (assq-ref c 'click-depth)
        d-before (true-depth) (true-psi))
(check-equal "the click found" 'click (assq-ref c 'why))
(check-true "the tip truly fell (a quarter of the thread's depth)" (> (- (true-depth) d-before) (/ (plan-ref plan 'thread-depth) 4)))
(check-true "at the nominal start, within the search's window"
            (< (abs (wrap180 (- (true-psi) (plan-ref plan 'start-yaw)))) (plan-ref plan 'window)))
(define t (turn-in plan h))
(format #t "turn-in: ~a after ~a deg, truth depth ~,3f mm\n" (assq-ref t 'why) (assq-ref t 'turned) (true-depth))
(check-equal "turned in from the click, it seats" 'seated (assq-ref t 'why))
(check-close "truly seated" 5.0 (true-depth) 0.25)
(check-summary)

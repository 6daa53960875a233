;;; SPDX-License-Identifier: Apache-2.0
;;; Cross-threading caught and recovered ((armmon thread)): the strategy winds and lands on the thread's start;
;;; then this test itself lifts the peg, tilts the tool TILT degrees and lands it again tilted (the strategy is not
;;; told). turn-in's own check must call it cross-threaded (too little advance, or the torque stop short of the
;;; seat); back-out and a new try (engage: wind upright, find-start, turn-in) must seat it. The truth is read
;;; only to check.
;;;   armmon run --contact exact --thread default --timing ideal tests/scheme/test-thread-cross.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon thread) (armmon truth) ((armmon strategy) #:select (plan-ref)) (armmon strategy-support))

(define tilt 8.0)  ; degrees: the bare world's cross-threaded start (docs/thread.md)
(define plan (thread-plan))
(define h (locate-hole))
(define w (wind plan h))
(check-true "the wind lands on the thread's start" (assq-ref w 'ok))
(define wound (assq-ref w 'joint-6))
;; What thread-insert keeps of the first wind for a retry: its joint 6 and where it landed.
(define plan2 (append `((wound-q6 . ,wound) (wound-xy . ,(assq-ref w 'landing-xy))) plan))

;; The test's own tilted start: up 1 mm over the top face, tilted about the tool's x through the tip, down again
;; compliant laterally (stiff in tilt: the arm holds it) until the thread pushes back.
(define gl (plan-ref plan 'gain-lateral))
(move-straight (pose* (tool-pose) (make-pose 0 0 (- (- (tip-depth h)) 1) 0 0 0)))
(move-straight (pose* (tool-pose) (make-pose 0 0 0 tilt 0 0)))
(mcomply (vector gl gl 0 0 0 0) (vector 0 0 5 0 0 0) (vector 0 0 10 0 0 0) (vector 0 0 10 0 0 0) #:timeout 20)
(format #t "tilted start: truth ~a\n" (truth-summary))
(check-true "tilted as the test asked" (> (assq-ref (truth-summary) 'tilt) (* 0.5 tilt)))

(define t (turn-in plan h))
(format #t "turn-in: ~a turned ~,1f deg, depth ~,3f mm, advance per turn ~a, torque ~a; truth depth ~,3f\n"
        (assq-ref t 'why) (assq-ref t 'turned) (assq-ref t 'tip-depth) (assq-ref t 'advance-per-turn)
        (or (assq-ref t 'torque) (assq-ref t 'torque-mean)) (assq-ref (truth-summary) 'depth))
(check-true "turn-in does not judge it seated" (not (assq-ref t 'ok)))
(check-true "turn-in's own check calls it cross-threaded" (assq-ref t 'cross-thread))
(check-true "by too little advance or too much torque" (memq (assq-ref t 'why) '(no-advance torque-short-of-seat)))
(check-true "truly not seated" (> (abs (- (assq-ref (truth-summary) 'depth) 5.0)) 0.25))

(define b (back-out plan2 h))
(check-true "backed out above the top face" (assq-ref b 'ok))
(define again (engage plan2 h))
(for-each (lambda (r) (format #t "retry ~a: ~a ~a\n" (assq-ref r (quote stage)) (assq-ref r (quote ok)) (assq-ref r (quote why)))) (reverse again))
(check-equal "the retry ends seated" 'seated (assq-ref (car again) 'why))
(format #t "recovered: truth ~a\n" (truth-summary))
(check-close "truly seated" 5.0 (assq-ref (truth-summary) 'depth) 0.25)
(check-true "upright" (< (assq-ref (truth-summary) 'tilt) 1))
(check-summary)

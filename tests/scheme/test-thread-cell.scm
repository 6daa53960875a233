;;; SPDX-License-Identifier: Apache-2.0
;;; The screw thread in the cell (--thread, sim/thread.h) with the arm, the wrist spring and the loop: the peg
;;; lands on the thread's start, advances a pitch a turn screwed in on MCOMPLY (compliant in z under a 5 N
;;; preload, turning about the tool's z), and seats: a torque stop at the shoulder, at the nominal seated depth.
;;;   armmon run --contact exact --thread default --timing ideal tests/scheme/test-thread-cell.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon truth) ((armmon strategy) #:select (strategy-plan plan-ref)) (armmon strategy-support))

(define thread (cell-ref 'thread))
(check-true "cell-info has the thread" (pair? thread))
(define pitch (assq-ref thread 'pitch))
(check-close "cell-info: the default pitch" 2.5 pitch 1e-9)
(check-close "cell-info: seated with the shoulder on the top face" 5.0 (assq-ref thread 'seated-depth) 1e-9)

(define plan (strategy-plan (cell-ref 'peg) #:vision-error '(0 0)))
(define gz (plan-ref plan 'gain-z))
(define gl (plan-ref plan 'gain-lateral))
(define (tool-z) (vector-ref (pose-position (tool-pose)) 2))  ; mm in W, up

;; Down from over the hole until the thread's start pushes back.
(define landed (mcomply (vector gl gl 0 0 0 0) (vector 0 0 5 0 0 0) (vector 0 0 10 0 0 0) (vector 0 0 40 0 0 0)
                        #:timeout 20))
(check-equal "lands on a force stop" 'force (completion-reason landed))
(check-true "on the thread's start, 2 to 3.5 mm down" (< 2 (assq-ref (truth-summary) 'depth) 3.5))

;; Screwing in: 20 degrees a command, compliant in z under 5 N, until the torque stop (300 N.mm) or 30 commands.
(define (turn-in)
  (mcomply (vector gl gl gz 0 0 0) (vector 0 0 (* gz 5) 0 0 20) (vector 0 0 40 0 0 300) (vector 0 0 0 0 0 20)
           #:timeout 20))
(define z0 (tool-z))
(define q0 (vector-ref (joint-angles) 5))
(define (run n zs)
  (let ((c (turn-in)))
    (if (or (>= n 30) (not (eq? (completion-reason c) 'constraint)))
        (values c (reverse zs))
        (run (+ n 1) (cons (tool-z) zs)))))
(call-with-values (lambda () (run 1 (list z0)))
  (lambda (c zs)
    ;; The advance once engaged, per turn, is a pitch. The default thread seats within a turn of its start: the
    ;; first 120 degrees ride the two starts' chamfers (about half the pitch's advance), the last 60 are the
    ;; seat's (the thread's axial play, 42 degrees, crossed with no advance); in between, commands 6 to the
    ;; fourth last.
    (let* ((k (- (length zs) 4)) (advance (- (list-ref zs 6) (list-ref zs k))) (per-turn (* advance (/ 360 (* 20 (- k 6))))))
      (format #t "advance: ~,4f mm over ~a deg: ~,4f mm a turn (pitch ~a)\n" advance (* 20 (- k 6)) per-turn pitch)
      (check-true "engaged over 100 degrees at least" (>= (- k 6) 5))
      (check-close "a pitch a turn" pitch per-turn 0.1))
    (format #t "stopped: ~a on axis ~a, ~,1f deg turned, depth ~,3f mm, torque ~,1f N.mm\n" (completion-reason c)
            (completion-ref c 'axis) (- (vector-ref (joint-angles) 5) q0) (assq-ref (truth-summary) 'depth)
            (vector-ref (completion-ref c 'wrench) 5))
    (check-equal "the seat stops the turn on torque" 'force (completion-reason c))
    (check-equal "on the torque axis" 5 (completion-ref c 'axis))
    (check-close "seated at the nominal depth" 5.0 (assq-ref (truth-summary) 'depth) 0.2)
    (check-true "within the wrist's stroke" (< (vector-ref (joint-angles) 5) 261))))
(check-summary)

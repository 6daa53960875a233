;;; SPDX-License-Identifier: Apache-2.0
;;; Motions through the Scheme face: the keyword options of mcomply, guarded moves, traces, units.
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (ice-9 rdelim) (srfi srfi-1))

(define (x-of v) (vector-ref v 0))
(define (y-of v) (vector-ref v 1))
(define (z-of v) (vector-ref v 2))

;; Up and clear of the block first.
(check-equal "move-relative up" 'reached (completion-reason (move-relative 0 0 -30 0 0 0)))

;; zero-sensor! lets the payload settle after a move before it tares: no bias is left to drift the arm.
(move-straight (translate-pose (tool-pose) 5 -5 0))
(zero-sensor!)
(check-equal "dwell holds and reports reached" 'reached (completion-reason (dwell 0.3)))
(let ((f (read-force)))
  (check-close "no lateral bias after the tare (x)" 0 (x-of f) 0.2)
  (check-close "no lateral bias after the tare (y)" 0 (y-of f) 0.2))
(check-error "dwell negative" 'wrong-type-arg (lambda () (dwell -1)) "negative")

;; The bias alone, in the paper's units: 10 mm/s for 1 s is 10 mm (within one 28 ms cycle).
(let ((c (mcomply #(0 0 0 0 0 0) #(0 0 10 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 1)))
  (check-equal "timeout" 'timeout (completion-reason c))
  (check-close "10 mm/s for 1 s" 10 (z-of (completion-ref c 'moved)) 0.3)
  (check-close "moved is bias x cycles x period" (* 10 (completion-ref c 'cycles) 0.028) (z-of (completion-ref c 'moved)) 1e-9)
  (check-close "the arm followed" (z-of (completion-ref c 'moved)) (z-of (completion-ref c 'displacement)) 0.1))

;; A constraint, in mm: stops on its axis within one cycle's travel.
(let ((c (mcomply #(0 0 0 0 0 0) #(0 0 -10 0 0 0) #(0 0 0 0 0 0) #(0 0 5 0 0 0))))
  (check-equal "constraint" 'constraint (completion-reason c))
  (check-equal "on z" 2 (completion-ref c 'axis))
  (check-true "within one cycle" (<= 5 (abs (z-of (completion-ref c 'moved))) (+ 5 0.28 1e-9))))

;; #:frame turns C: a bias along C's x moves along the tool's y.
(let* ((before (pose-position (tool-pose)))
       (c (mcomply #(0 0 0 0 0 0) #(5 0 0 0 0 0) #(0 0 0 0 0 0) #(3 0 0 0 0 0) #:frame (make-pose 0 0 0 0 0 90)))
       (after (pose-position (tool-pose))))
  (check-equal "rotated frame: constraint on C's x" 0 (completion-ref c 'axis))
  ;; The tool's y is W's -y (the tool points down): C's +x is W's -y.
  (check-close "moved along W's -y" -3.1 (- (y-of after) (y-of before)) 0.2)
  (check-close "not along W's x" 0 (- (x-of after) (x-of before)) 0.05))

;; #:max-speed clips.
(let ((c (mcomply #(0 0 0 0 0 0) #(20 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.5 #:max-speed #(4 0 0 0 0 0))))
  (check-close "max-speed clips 20 to 4 mm/s" (* 4 (completion-ref c 'cycles) 0.028) (x-of (completion-ref c 'moved)) 1e-9))

;; #:start-ramp ramps the bias from 0 over S seconds: the travel is v (t - S / 2) once past it (here 28 ms cycles,
;; the paper's, so the ramp's integral is commanded cycle by cycle), on the ramped axes only.
(let* ((c (mcomply #(0 0 0 0 0 0) #(10 10 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.5
                   #:start-ramp #(0.1 0 0 0 0 0)))
       (t (* (completion-ref c 'cycles) 0.028)))
  (check-close "start-ramp: x travels v (t - ramp / 2)" (* 10 (- t 0.05)) (x-of (completion-ref c 'moved)) 1e-9)
  (check-close "start-ramp: y, not ramped, steps" (* 10 t) (y-of (completion-ref c 'moved)) 1e-9))
(let ((c (mcomply #(0 0 0 0 0 0) #(0 0 -10 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.5 #:start-ramp 0.1)))
  (check-close "start-ramp: a number ramps every axis" (* -10 (- (* (completion-ref c 'cycles) 0.028) 0.05))
               (z-of (completion-ref c 'moved)) 1e-9))
;; Bad ramps: one line naming the argument, and nothing moves.
(let ((before (pose-position (tool-pose)))
      (bad (lambda (ramp) (lambda () (mcomply #(0 0 0 0 0 0) #(5 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0)
                                              #:timeout 0.2 #:start-ramp ramp)))))
  (check-error "start-ramp negative" 'wrong-type-arg (bad -0.04) "start ramp in s" "must not be negative")
  (check-error "start-ramp NaN" 'wrong-type-arg (bad (/ 0. 0.)) "start ramp in s" "finite")
  (check-error "start-ramp a symbol" 'wrong-type-arg (bad 'slow) "start ramp in s" "a number or one per axis")
  (check-error "start-ramp five axes" 'wrong-type-arg (bad #(0 0 0.04 0 0)) "start ramp" "6 elements")
  (check-error "start-ramp a negative axis" 'wrong-type-arg (bad #(0 0 -0.04 0 0 0)) "start ramp" "element 2 is negative")
  (catch #t (bad -1)
    (lambda (k . args)
      (check-true "start-ramp: the error is one line"
                  (not (string-index (apply simple-format #f (cadr args) (or (caddr args) '())) #\newline)))))
  (check-close "start-ramp: a refused command moves nothing" 0
               (- (x-of (pose-position (tool-pose))) (x-of before)) 1e-9))

;; #:cumulative? #f: the spring; the offset is (gain*f + bias) x 1 s from the nominal pose, not growing.
(let ((c (mcomply #(0 0 0 0 0 0) #(2 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.5 #:cumulative? #f)))
  (check-close "spring offset" 2 (x-of (completion-ref c 'moved)) 1e-9))

;; A guarded move down onto the block's top face, beside the hole: stops on the force and reports it.
(move-straight (translate-pose (tool-pose) 35 0 0))
(zero-sensor!)
(set-speed! 5)
(let* ((target (translate-pose (tool-pose) 0 0 -70))
       (c (guarded-move target #(0 0 5 0 0 0))))
  (check-equal "guarded-move stops on force" 'force (completion-reason c))
  (check-equal "on z" 2 (completion-ref c 'axis))
  (check-true "the force is reported" (< (z-of (completion-ref c 'wrench)) -5))
  (check-close "resting on the top face" 0 (assq-ref (peg-in-hole) 'depth) 0.3))

;; #:accommodation: a 6x6 matrix in place of the gain, pushing on the top face. The bias presses along z (the face
;; pushes back, fz < 0, and the z gain balances it); the one off-diagonal term, x from fz, moves the arm along x,
;; which has no bias and no gain of its own; y, coupled to nothing, does not move at all. (The guarded move has
;; left the peg pressing with some 30 N: the z gain, low enough for the stiff contact, backs it off to 5 N.)
(let* ((before (pose-position (tool-pose)))
       (c (mcomply #f #(0 0 1 0 0 0) #(0 0 100 0 0 0) #(0 0 0 0 0 0) #:timeout 1
                   #:accommodation #(#(0 0 .5 0 0 0) #(0 0 0 0 0 0) #(0 0 .2 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0))))
       (after (pose-position (tool-pose)))
       (moved (completion-ref c 'moved)))
  (check-equal "accommodation accepted" 'timeout (completion-reason c))
  (check-true "pushing on the face" (< -8 (z-of (completion-ref c 'wrench)) -2))
  (check-true "x from fz: the arm was sent along -x" (< (x-of moved) -0.2))
  (check-true "and went there" (< (x-of (completion-ref c 'displacement)) -0.1))
  ;; The tool points down: its x is W's x.
  (check-true "along W's -x" (< (- (x-of after) (x-of before)) -0.1))
  (check-close "y is coupled to nothing" 0 (y-of moved) 1e-12))

;; with-trace writes a CSV whose header names the columns and records the seed.
(define trace-file (string-append (or (getenv "TMPDIR") "/tmp") "/armmon-test-motion-" (number->string (getpid)) ".csv"))
(with-trace trace-file (lambda () (move-relative 0 0 -5 0 0 0)))
(let* ((port (open-input-file trace-file))
       (lines (let loop ((acc '())) (let ((l (read-line port))) (if (eof-object? l) (reverse acc) (loop (cons l acc)))))))
  (close-port port)
  (delete-file trace-file)
  (check-true "the header records the seed" (string-contains (list-ref lines 1) "seed = "))
  (check-true "a column header with units" (find-tail (lambda (l) (string-prefix? "time_s,cycle,fx_N" l)) lines))
  (check-true "rows were written" (> (length lines) 30)))

(check-summary)

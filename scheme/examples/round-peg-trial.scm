;;; One trial of the paper's round-peg command, for campaigns (tools/reproduce.py).
;;; armmon run --seed S --timing T scheme/examples/round-peg-trial.scm THRESHOLD-N TIMEOUT-S
;;; prints one line: key=value pairs in the paper's units.
(define args (cddr (command-line)))
(define threshold (string->number (car args)))
(define timeout (string->number (cadr args)))

(define hole (locate-hole 1.5 2))
(move-straight (pose* hole (make-pose 0 0 -30 0 0 0)))
(zero-sensor!)
(define start (sim-time))
(define c (mcomply #(1 1 1 .01 .01 .01) #(0 0 10 0 0 0) (vector 0 0 threshold 0 0 0) #(0 0 0 0 0 0)
                   #:timeout timeout))
(define truth (peg-in-hole))
(define first-bottom (assq-ref truth 'first-bottom-time))
(format #t "reason=~a depth_mm=~,3f final_fz_N=~,2f peak_fz_N=~,2f bottom_touches=~a time_to_bottom_s=~a elapsed_s=~,3f\n"
        (assq-ref c 'reason) (assq-ref truth 'depth) (vector-ref (assq-ref c 'wrench) 2)
        (vector-ref (assq-ref c 'peak-wrench) 2) (assq-ref truth 'bottom-touches)
        (if first-bottom (format #f "~,3f" (- first-bottom start)) "-") (assq-ref c 'time))

;;; SPDX-License-Identifier: Apache-2.0
;;; The bayonet insertion ((armmon bayonet)) stage by stage, printing where the peg and its pins are after each:
;;; the data behind the bayonet's drawings in docs/strategy.md (tools/strategy_figures.py --strategy bayonet).
;;;   armmon run --contact exact --bayonet SPEC [--timing T] [--seed S] scheme/examples/bayonet-stages.scm
;;; Exits 1 when the strategy or the truth says not locked. Prints, in mm and degrees, in the TRUE hole frame
;;; (ground truth, for the reader; z into the hole, the slot k at 360 k / pins degrees about z from its +x):
;;;   bayonet PINS PIN-D PIN-LENGTH PIN-HEIGHT SLOT-WIDTH FOOT-DEPTH TURN    the nominal bayonet (cell-info)
;;;   peg RADIUS LENGTH clearance C depth D hole-chamfer W
;;;   estimate X Y YAW           where the vision system put the hole (its error)
;;;   stage NAME WHY OK T  X Y Z  R00 R01 R02 R10 R11 R12 R20 R21 R22  FX FY FZ TX TY TZ
;;;                              the peg's tip frame after the stage, and the sensor's sample that ended the stage's
;;;                              last command (N, N·mm, in the command's frame; 0 when the stage has none)
;;;   result OUTCOME SELF-JUDGED
(use-modules (armmon bayonet) (armmon truth) (armmon example) (ice-9 format))

(define args (example-arguments "armmon run --contact exact --bayonet SPEC [--seed S] scheme/examples/bayonet-stages.scm"))
(unless (null? args) (usage-error "expected no arguments, got ~a" (length args)))
(define b (or (assq-ref (cell-info) 'bayonet)
              (usage-error "the cell has no bayonet: armmon run --contact exact --bayonet default ...")))
(define hole (locate-hole))

(define (numbers . xs) (string-join (map (lambda (x) (format #f "~,4f" x)) xs) " "))
(define (v v i) (vector-ref v i))
(define info (cell-info))
(define radius (/ (cadr (with-input-from-string (assq-ref info 'peg) read)) 2))

(format #t "bayonet ~a ~a\n" (assq-ref b 'pins)
        (apply numbers (map (lambda (k) (assq-ref b k)) '(pin-diameter pin-length pin-height slot-width foot-depth turn))))
(format #t "peg ~a clearance ~a depth ~a hole-chamfer ~a\n"
        (numbers radius (assq-ref info 'peg-length)) (numbers (assq-ref info 'clearance))
        (numbers (assq-ref info 'depth)) (numbers (assq-ref info 'hole-chamfer)))
(let* ((E (pose* (pose-inverse (hole-pose)) hole)) (xyz (pose-position E)))
  (format #t "estimate ~a\n" (numbers (v xyz 0) (v xyz 1) (vector-ref (pose-angles E) 2))))

(define (print-stage r)
  (let* ((X (assq-ref (peg-in-hole) 'pose)) (row (lambda (i) (v X i)))
         (w (or (assq-ref r 'wrench) #(0 0 0 0 0 0))))
    (format #t "stage ~a ~a ~a ~a  ~a  ~a  ~a\n" (assq-ref r 'stage) (or (assq-ref r 'why) (assq-ref r 'reason))
            (if (assq-ref r 'ok) 1 0) (numbers (sim-time))
            (numbers (v (row 0) 3) (v (row 1) 3) (v (row 2) 3))
            (string-join (map (lambda (i) (numbers (v (row i) 0) (v (row i) 1) (v (row i) 2))) '(0 1 2)) " ")
            (apply numbers (vector->list w)))
    '()))

(define result (bayonet-insert hole #:observe print-stage))
;; Scored as bayonet-insert.scm scores it (the tip at the foot, the turn made), after the strategy returned.
(define depth (assq-ref (truth-summary) 'depth))
(define X (tool-in-hole))
(define yaw (* (atan (v (v X 1) 0) (v (v X 0) 0)) (/ 180 3.141592653589793)))
(define period (/ 360.0 (assq-ref b 'pins)))
(define off (let ((a (- yaw (assq-ref b 'turn)))) (- a (* period (round (/ a period))))))
(define locked (and (> depth (- (+ (- (assq-ref b 'foot-depth) (/ (assq-ref b 'pin-diameter) 2)) (assq-ref b 'pin-height))
                                (- (assq-ref b 'slot-width) (assq-ref b 'pin-diameter)) 0.2))
                    (< (abs off) 2.5)))
(format #t "result ~a ~a\n" (if locked 'locked 'failed) (assq-ref result 'outcome))
(finish-example (and locked (eq? (assq-ref result 'outcome) 'locked)) "the bayonet did not lock")

;;; SPDX-License-Identifier: Apache-2.0
;;; The oriented insertion of a non-convex peg (issue #15), one trial, with what the strategy derives from the
;;; section printed first.
;;;   armmon run --contact exact --peg SHAPE [--seed S] scheme/examples/nonconvex-insert.scm [SHAPE]
;;; SHAPE is the cell's peg (--peg: a library name, l-shape t-shape cross star u-shape, or any simple polygon in mm,
;;; e.g. '(polygon (0 0) (42 0) (42 14) (28 14) (28 28) (14 28) (14 42) (0 42))'); if given here it must be the
;;; same. A non-convex peg needs the exact contact engine (--contact exact: the hull backend refuses it).
;;;
;;; What it prints, from the section alone (never its name): the outline's corners, convex or re-entrant (interior
;;; angle above 180 degrees); those on the convex hull; the target point the strategy leads with (a corner of the
;;; hull that is a corner of the section: target-point's rule 6) and its reason; the plan's shift, tilt and the yaw
;;; the clearance allows. Then one trial of `oriented-insert`, scored by the truth as oriented-insert.scm scores it.
;;; Exits 1 when the peg was not inserted (or the strategy judged itself wrongly), 2 on bad arguments.
(use-modules (armmon strategy) (armmon truth) (armmon example) (ice-9 format) (srfi srfi-1))

(define args (example-arguments "armmon run --contact exact --peg SHAPE scheme/examples/nonconvex-insert.scm [SHAPE]"))
(when (> (length args) 1) (usage-error "expected at most SHAPE; got ~a arguments" (length args)))
(define shape (example-shape (and (pair? args) (car args))))

(define (vx v) (vector-ref v 0))
(define (vy v) (vector-ref v 1))
(define outline (assq-ref (shape-info shape) 'outline))

;; Each corner's turn: left (convex) or right (re-entrant), from the cross product of its two edges.
(define (corner-turns pts)
  (let* ((n (length pts)) (at (lambda (i) (list-ref pts (modulo i n)))))
    (map (lambda (i)
           (let* ((a (at (- i 1))) (b (at i)) (c (at (+ i 1)))
                  (cross (- (* (- (vx b) (vx a)) (- (vy c) (vy b))) (* (- (vy b) (vy a)) (- (vx c) (vx b))))))
             (if (> cross 0) 'convex 're-entrant)))
         (iota n))))

;; A corner is on the convex hull's boundary when some line through it has the whole outline on one side: every
;; direction in 2 degree steps is tried (a corner on a hull edge, as a U's at its slot's mouth, counts too).
(define (on-hull? pts p)
  (let ((side (lambda (nx ny) (every (lambda (q) (<= (+ (* nx (- (vx q) (vx p))) (* ny (- (vy q) (vy p)))) 1e-9)) pts))))
    (any (lambda (k) (let ((a (* k (/ 3.141592653589793 90)))) (side (cos a) (sin a)))) (iota 180))))

(define turns (corner-turns outline))
(define re-entrant (filter-map (lambda (p t) (and (eq? t 're-entrant) p)) outline turns))
(define hull (filter (lambda (p) (on-hull? outline p)) outline))
(format #t "section ~a: ~a corners, ~a re-entrant, ~a on the convex hull\n" shape (length outline) (length re-entrant)
        (length hull))
(for-each (lambda (p t) (format #t "  corner (~,2f ~,2f) mm ~a~a\n" (vx p) (vy p) t
                                (if (member p hull) ", on the hull's boundary" "")))
          outline turns)

(define tp (target-point shape))
(format #t "target point (~,2f ~,2f) mm: ~a\n" (vx (assq-ref tp 'point)) (vy (assq-ref tp 'point)) (assq-ref tp 'reason))
(define plan (strategy-plan shape))
(format #t "plan: shift ~,2f mm, tilt ~,2f deg, allowed yaw ~,3f deg, far side ~,2f mm behind the target point\n"
        (plan-ref plan 'shift) (plan-ref plan 'tilt) (plan-ref plan 'allowed-yaw) (plan-ref plan 'far-reach))

(define result (oriented-insert shape (locate-hole)))
(define truth (truth-summary))
(define seated (seated?))
(define self-judged (assq-ref result 'outcome))
(format #t "outcome=~a self_judged=~a failed_stage=~a depth_mm=~,3f tilt_deg=~,3f yaw_deg=~,3f\n"
        (if seated 'inserted 'failed) self-judged (or (assq-ref result 'failed-stage) "-")
        (assq-ref truth 'depth) (assq-ref truth 'tilt) (assq-ref truth 'yaw))
(finish-example (and seated (eq? self-judged 'inserted))
                (if (eq? self-judged 'inserted) "judged itself inserted but is not seated (a false success)"
                    (format #f "not inserted (~a)" (or (assq-ref result 'failed-stage) "-"))))

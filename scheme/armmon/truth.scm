;;; SPDX-License-Identifier: Apache-2.0
;;; (armmon truth): the simulation's ground truth, for scoring and tests only (docs/scheme-api.md, "Ground truth").
;;;
;;; A real cell has no such thing: the strategy ((armmon strategy)) sees the world through the arm's pose, the force
;;; sensor and the vision system, and must not import this module (tests/scheme/test-truth.scm fails if it does).
;;; The scorer reads it after the strategy returns (scheme/examples/oriented-insert.scm, which `armmon insert` runs).
;;; The primitives here are those the registry flags `truth` (daemon/guile/primitive_registry.h); a TCP client's
;;; sandbox has them only when the server was started with `--scoring yes`.
(define-module (armmon truth)
  #:use-module (armmon core)
  #:use-module (armmon primitives)
  #:use-module (ice-9 format)
  #:export (tool-in-hole point-in-hole truth-summary seated? truth-names drawn-world-fields))

(module-re-export! (current-module) (%primitive-names 'public 'truth))

(define (truth-names)
  "(truth-names): the ground-truth primitives, as the registry lists them."
  (%primitive-names 'public 'truth))

(define (tool-in-hole)
  "(tool-in-hole): the tool pose in the TRUE hole frame H (mm), from the arm's pose and (hole-pose)."
  (pose* (pose-inverse (hole-pose)) (tool-pose)))

(define (point-in-hole p)
  "(point-in-hole #(X Y Z)): the point P of the tool frame (mm) in the TRUE hole frame, #(x y z) (z: depth below
the top face)."
  (let ((X (tool-in-hole)))
    (list->vector
     (map (lambda (i)
            (let ((r (vector-ref X i)))
              (+ (* (vector-ref r 0) (vector-ref p 0)) (* (vector-ref r 1) (vector-ref p 1))
                 (* (vector-ref r 2) (vector-ref p 2)) (vector-ref r 3))))
          '(0 1 2)))))

(define (truth-summary)
  "(truth-summary): the peg's true depth (mm), tilt and yaw (degrees) and lateral offset (mm) in the hole, an alist."
  (let ((t (peg-in-hole)))
    (list (cons 'depth (assq-ref t 'depth)) (cons 'tilt (assq-ref t 'tilt)) (cons 'yaw (assq-ref t 'yaw))
          (cons 'lateral (assq-ref t 'lateral)))))

(define (seated?)
  "(seated?): the scorer's verdict from ground truth: the peg's tip within 1 mm of the hole's bottom (cell-info's
depth) with a tilt under 1 degree."
  (let ((t (peg-in-hole)))
    (and (> (assq-ref t 'depth) (- (assq-ref (cell-info) 'depth) 1)) (< (assq-ref t 'tilt) 1))))

(define (drawn-world-fields)
  "(drawn-world-fields): the world the trial drew, as the ` key=value` fields of a trial's line that `armmon insert`
reads into the campaign file (docs/campaigns.md): the vision system's persistent error (in the block's frame), the
block's pose, the clearance, the perturbation, the clocks and, with `--grasp-error`, the grasp. Ground truth: for
the scorer, after the strategy."
  (let* ((fmt (lambda (x) (if (real? x) (format #f "~,3f" x) (format #f "~a" x))))
         (drawn (drawn-world)) (b (assq-ref drawn 'block)) (v (assq-ref drawn 'vision-error))
         (p (assq-ref drawn 'perturbation)) (c (assq-ref drawn 'clocks))
         (vec (lambda (x) (string-join (map fmt (vector->list x)) ","))))
    (string-append
     (format #f " vision_x_mm=~a vision_y_mm=~a vision_yaw_deg=~a hole_x_mm=~a hole_y_mm=~a hole_yaw_deg=~a clearance_mm=~a"
             (fmt (assq-ref v 'x)) (fmt (assq-ref v 'y)) (fmt (assq-ref v 'yaw))
             (fmt (assq-ref b 'x)) (fmt (assq-ref b 'y)) (fmt (assq-ref b 'yaw))
             (format #f "~,4f" (assq-ref (cell-info) 'clearance)))
     (format #f " perturb=~a friction=~a compliance_scale=~a payload_mass_scale=~a com_offset_mm=~a sensor_gain=~a"
             (assq-ref p 'level) (fmt (assq-ref p 'friction)) (fmt (assq-ref p 'compliance-scale))
             (fmt (assq-ref p 'payload-mass-scale)) (vec (assq-ref p 'com-offset))
             (format #f "~{~,4f~^,~}" (vector->list (assq-ref p 'sensor-gain))))
     (format #f " sensor_crosstalk=~a bias_drift=~a converter_bits=~a hole_chamfer_mm=~a sensor_clock_ppm=~a controller_clock_ppm=~a"
             (format #f "~,4f" (assq-ref p 'sensor-crosstalk)) (format #f "~{~,6f~^,~}" (vector->list (assq-ref p 'bias-drift)))
             (assq-ref p 'converter-bits) (fmt (assq-ref p 'hole-chamfer))
             (fmt (assq-ref c 'sensor-ppm)) (fmt (assq-ref c 'controller-ppm)))
     ;; The grasp only where --grasp-error drew one: every other trial's line stays as it was.
     (let ((g (assq-ref drawn 'grasp)))
       (if (and g (> (apply max (vector->list (assq-ref g 'bound))) 0))
           (format #f " grasp_tilt_deg=~a grasp_axis_deg=~a grasp_offset_mm=~a"
                   (fmt (assq-ref g 'tilt)) (fmt (assq-ref g 'axis)) (vec (assq-ref g 'offset)))
           "")))))

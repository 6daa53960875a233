;;; SPDX-License-Identifier: Apache-2.0
;;; (armmon core): the arm monitor's Scheme face, in the paper's units (mm, degrees, N, N·mm, s).
;;; The C++ primitives live in (armmon primitives); this module adds the keyword interfaces and helpers.
(define-module (armmon core)
  #:use-module (armmon primitives)
  #:use-module (ice-9 optargs)
  #:export (mcomply guarded-move with-trace completion-ref completion-reason
            identity-pose translate-pose))

;; Every public primitive (one whose name has no leading %) is part of this module as it is, read from the
;; registry (daemon/guile/primitive_registry.h); the %-named ones stand behind the procedures below. The ground
;; truth (flagged truth: hole-pose, peg-in-hole) is not: it lives in (armmon truth), which a strategy's module
;; must not import (tests/scheme/test-truth.scm).
(module-re-export! (current-module)
                   (let ((truth (%primitive-names 'truth)))
                     (filter (lambda (name) (not (memq name truth))) (%primitive-names 'public))))

(define* (mcomply gain bias threshold constraint
                  #:key (timeout 60) (accommodation #f) (frame #f) (cumulative? #t) (max-speed #f) (start-ramp #f))
  "(mcomply GAIN BIAS THRESHOLD CONSTRAINT [#:timeout S] [#:accommodation M] [#:frame X] [#:cumulative? B]
[#:max-speed V] [#:start-ramp S]): the paper's hybrid force-position command. Four 6-vectors (vectors or lists) in the compliance
frame C (default: the centre of the peg's tip, tool axes). Every ALTER cycle the commanded speed is
gain*force + bias, component by component (or ACCOMMODATION, a 6x6 matrix, times the force), and the offsets
accumulate. It ends when |force_i| > threshold_i or |moved_i| > constraint_i on any axis (0: unlimited), or after
TIMEOUT simulated seconds (0: none). Units: gain (mm/s)/N and (deg/s)/(N·mm); bias mm/s and deg/s; threshold
N and N·mm; constraint mm and degrees. FRAME is C's pose in the tool frame (mm). With #:cumulative? #f each
cycle's offset is (gain*force + bias) x 1 s from the nominal pose (a spring). #:max-speed V clips each axis's |speed|
(mm/s, deg/s; 0: none). #:start-ramp S (simulated seconds >= 0, a number for every axis or a 6-vector, one per
axis; #f or 0: a step, the paper's) ramps the bias linearly from 0 over S from the command's start: a step to
speed v rings the payload on the wrist's spring by up to v sqrt(K m), a ramp by at most 2 m v / S and not at all
for a ring of period S (docs/mcomply.md). Returns a completion alist."
  (%mcomply gain bias threshold constraint timeout accommodation frame cumulative? max-speed start-ramp))

(define* (guarded-move pose thresholds #:key (frame #f) (timeout #f))
  "(guarded-move X THRESHOLDS [#:frame X_TC] [#:timeout S]): a straight-line move of the tool to pose X (mm, W)
that stops when any |force_i| exceeds THRESHOLDS_i (N and N·mm in the compliance frame; 0: unguarded). Returns a
completion: reason `force` with the axis and the wrench, or `reached`."
  (%guarded-move pose thresholds frame timeout))

(define (with-trace file thunk)
  "(with-trace FILE THUNK): runs THUNK while every controller cycle is written to the CSV trace FILE."
  (dynamic-wind
    (lambda () (%trace-start file))
    thunk
    (lambda () (%trace-stop))))

(define (completion-ref completion key)
  "(completion-ref C KEY): the value under KEY in a completion (or any alist), #f when absent."
  (let ((entry (assq key completion)))
    (and entry (cdr entry))))

(define (completion-reason completion)
  "(completion-reason C): why the motion ended: force, constraint, timeout, abort, protective-stop or reached."
  (completion-ref completion 'reason))

(define identity-pose
  #(#(1 0 0 0) #(0 1 0 0) #(0 0 1 0) #(0 0 0 1)))

(define (translate-pose pose dx dy dz)
  "(translate-pose X DX DY DZ): X moved by (DX DY DZ) mm along its parent's axes."
  (pose* (make-pose dx dy dz 0 0 0) pose))

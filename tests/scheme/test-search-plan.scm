;;; SPDX-License-Identifier: Apache-2.0
;;; Search-first (issue #15, task 2): the plan chooses to search for the hole first exactly when the vision error
;;; is past what the target point's shift can cover, and then plans the rest for the search's residual error.
;;;   armmon run tests/scheme/test-search-plan.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon strategy))

(define pi 3.141592653589793)
(define (plan shape mm) (strategy-plan shape #:vision-error (list mm 5)))

(define (shift-bound shape)
  "The largest position error (mm) the shift covers, from target-shift's rule solved for the error: the shift
(e + 1.5 + c) / sin(alpha/2), with e = e-pos + r sin(5 deg), must stay within 0.95 (r + min-width / 2)."
  (let* ((p (plan shape 0)) (r (plan-ref p 'target-radius)) (c (plan-ref p 'clearance))
         (half (* (/ (min (plan-ref p 'interior-angle) 180) 2) (/ pi 180))))
    (- (* 0.95 (+ r (/ (plan-ref p 'min-width) 2)) (sin half)) 1.5 c (* r (sin (* 5 (/ pi 180)))))))

(for-each
 (lambda (shape)
   (let* ((bound (shift-bound shape))
          (below (plan shape (- bound 0.05)))
          (above (plan shape (+ bound 0.05)))
          (pitch (plan-ref above 'search-pitch))
          (residual (plan shape pitch)))
     (check-true (format #f "~a: bound ~,2f mm" shape bound) (> bound 0))
     (check-equal (format #f "~a: just below the shift's bound, no search first" shape) #f
                  (plan-ref below 'search-first))
     (check-equal (format #f "~a: just past it, search first (not a refusal)" shape) #t
                  (plan-ref above 'search-first))
     (check-close (format #f "~a: past it the plan is made for the pitch's error" shape) pitch
                  (plan-ref above 'plan-error) 1e-9)
     (check-close (format #f "~a: so its shift is the plan's at the pitch" shape) (plan-ref residual 'shift)
                  (plan-ref above 'shift) 1e-9)
     (check-close (format #f "~a: and so is its tilt" shape) (plan-ref residual 'tilt) (plan-ref above 'tilt) 1e-9)
     (check-true (format #f "~a: the search covers the assumed error (radius ~,2f mm)" shape
                         (plan-ref above 'search-radius))
                 (>= (plan-ref above 'search-radius) (+ bound 0.05)))
     (check-true (format #f "~a: part 1's travel crosses the whole hole along d (~,1f mm)" shape
                         (plan-ref above 'corner-travel))
                 (>= (plan-ref above 'corner-travel) (+ (plan-ref above 'far-reach) (* 2 (plan-ref above 'clearance)))))
     (check-close (format #f "~a: the whole spiral's way is pi R^2 / pitch" shape)
                  (/ (* pi (expt (plan-ref above 'search-radius) 2)) pitch) (plan-ref above 'search-path) 1e-6)
     (check-close (format #f "~a: and its time that over the speed" shape)
                  (/ (plan-ref above 'search-path) (plan-ref above 'search-speed)) (plan-ref above 'search-time) 1e-6)))
 '((circle 25) (regular 3 70) (rectangle 40 40) (rectangle 60 20)))

;; The paper's error on its pegs: the shift covers it, no search first.
(for-each (lambda (shape) (check-equal (format #f "~a at the paper's 6.35 mm: no search first" shape) #f
                                       (plan-ref (plan shape 6.35) 'search-first)))
          '((circle 25) (regular 3 70) (rectangle 40 40)))
;; A pitch past the section's reach: the same one-line refusal as before.
(check-error "a section too narrow for even the search's residual error is refused" 'bad-shape
             (lambda () (plan '(circle 4) 25.4)) "vision error (25.4 mm" "even after a search" "needs a shift of")
(check-error "and one too narrow at the paper's error is refused as before" 'bad-shape
             (lambda () (plan '(circle 4) 2)) "vision error (2 mm, 5 deg) needs a shift of")

(check-summary)

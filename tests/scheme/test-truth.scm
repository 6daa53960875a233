;;; SPDX-License-Identifier: Apache-2.0
;;; Ground truth out of the strategy's reach (issue #13, point 3): the truth lives in (armmon truth), which neither
;;; (armmon core) re-exports nor (armmon strategy) imports; the check below fails if the strategy's module imports
;;; it (or (armmon primitives), where the truth's primitives are defined) or can see hole-pose or peg-in-hole.
;;;   armmon run tests/scheme/test-truth.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (armmon strategy) (armmon bayonet) (armmon thread))

(define truth-names '(hole-pose drawn-world peg-in-hole))
(define forbidden-modules '((armmon truth) (armmon primitives)))

(define (imports module)
  "The names of the modules MODULE imports."
  (map module-name (module-uses module)))

(define (sees-truth? module)
  "What the test asserts of (armmon strategy): does MODULE import the truth or see any of its names?"
  (or (and (or-map (lambda (m) (member m forbidden-modules)) (imports module)) #t)
      (and (or-map (lambda (name) (module-variable module name)) truth-names) #t)))

(define strategy (resolve-module '(armmon strategy)))
(check-true (format #f "the strategy's module imports no truth (it imports ~a)" (imports strategy))
            (not (or-map (lambda (m) (member m forbidden-modules)) (imports strategy))))
(for-each (lambda (name)
            (check-true (format #f "~a is unbound in the strategy's module" name)
                        (not (module-variable strategy name))))
          truth-names)
(check-true "the strategy's module does not see the truth" (not (sees-truth? strategy)))
;; The bayonet's strategy (scheme/armmon/bayonet.scm) likewise.
(let ((bayonet (resolve-module '(armmon bayonet))))
  (check-true (format #f "the bayonet's module imports no truth (it imports ~a)" (imports bayonet))
              (not (or-map (lambda (m) (member m forbidden-modules)) (imports bayonet))))
  (check-true "the bayonet's module does not see the truth" (not (sees-truth? bayonet))))
;; The thread's strategy (scheme/armmon/thread.scm) likewise.
(let ((thread (resolve-module '(armmon thread))))
  (check-true (format #f "the thread's module imports no truth (it imports ~a)" (imports thread))
              (not (or-map (lambda (m) (member m forbidden-modules)) (imports thread))))
  (check-true "the thread's module does not see the truth" (not (sees-truth? thread))))

;; The check catches a module that does import it (so the assertions above can fail).
(define cheating-strategy (make-fresh-user-module))
(module-use! cheating-strategy (resolve-interface '(armmon core)))
(module-use! cheating-strategy (resolve-interface '(armmon truth)))
(check-true "the check catches a module that imports (armmon truth)" (sees-truth? cheating-strategy))

;; (armmon core) has none of it; (armmon truth) has it all; the registry's `truth` flag is the list.
(let ((core (resolve-interface '(armmon core))) (truth (resolve-interface '(armmon truth))))
  (for-each (lambda (name)
              (check-true (format #f "(armmon core) does not export ~a" name) (not (module-variable core name)))
              (check-true (format #f "(armmon truth) exports ~a" name) (procedure? (module-ref truth name))))
            truth-names)
  (check-equal "the truth's primitives are those the registry flags truth" truth-names
               ((module-ref truth 'truth-names))))

;; The local shell (this script) is the scorer's: it has the truth.
(check-true "the local shell has (hole-pose)" (vector? (hole-pose)))
(check-true "the scorer's verdict is a boolean" (boolean? (seated?)))

(check-summary)

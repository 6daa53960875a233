;;; SPDX-License-Identifier: Apache-2.0
;;; armmon's modules run as the bytecode the build compiled (tools/compile-scheme.scm, daemon/guile/shell.cc's
;;; %load-compiled-path), not in Guile's interpreter: a procedure of each module carries its own source file in
;;; its debug information, where an interpreted one carries ice-9/eval.scm's.
;;;   armmon run tests/scheme/test-compiled.scm
(add-to-load-path (dirname (cadr (command-line))))
(use-modules (check) (system vm program) (srfi srfi-1) (ice-9 ftw))

(define (source-file procedure)
  "The file PROCEDURE's code was compiled from (#f if it carries none)."
  (let ((sources (program-sources procedure)))
    (and (pair? sources) (source:file (car sources)))))

(define (compiled-from? procedure file)
  (let ((f (source-file procedure)))
    (and (string? f) (string-suffix? file f))))

(define (a-procedure module)
  "A procedure defined in MODULE itself (not re-exported from another)."
  (let ((m (resolve-module module)))
    (find (lambda (p) (and (program? p) (compiled-from? p (module-file module))))
          (module-map (lambda (name var) (and (variable-bound? var) (variable-ref var))) m))))

(define (module-file module)
  (string-append (string-join (map symbol->string module) "/") ".scm"))

;; Every module in scheme/armmon/, so that a new one cannot be left out of the build's compile step.
(define modules
  (let ((dir (dirname (%search-load-path "armmon/core.scm"))))
    (map (lambda (file) (list 'armmon (string->symbol (basename file ".scm"))))
         (scandir dir (lambda (f) (string-suffix? ".scm" f))))))
(check-true "the modules are found" (>= (length modules) 8))
(for-each
 (lambda (module)
   (check-true (format #f "~a runs compiled" module) (procedure? (a-procedure module))))
 modules)

;; The check can fail: an interpreted procedure's code is the interpreter's.
(define interpreted (eval '(lambda (x) (* 2 x)) (current-module)))
(check-true "an interpreted procedure is told apart" (not (compiled-from? interpreted "armmon/strategy.scm")))
(check-true "... its code is ice-9/eval.scm's" (compiled-from? interpreted "ice-9/eval.scm"))

(check-summary)

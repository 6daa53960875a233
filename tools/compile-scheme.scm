;;; SPDX-License-Identifier: Apache-2.0
;;; Compiles armmon's Scheme modules to Guile bytecode at build time, so that the strategy runs compiled, not
;;; in Guile's interpreter (which spent a third of a trial's CPU time in eval.scm and its garbage).
;;;   armmon run tools/compile-scheme.scm SOURCE-DIR OUTPUT-DIR MODULE.scm ...
;;; Each MODULE.scm (relative to SOURCE-DIR, e.g. armmon/strategy.scm) becomes OUTPUT-DIR/armmon/strategy.go,
;;; where daemon/guile/shell.cc's %load-compiled-path finds it. Run by armmon itself: the modules import
;;; (armmon primitives), which only armmon defines. Exits 1 on the first module that does not compile.
(use-modules (system base compile))

(define args (cddr (command-line)))
(when (< (length args) 3)
  (format (current-error-port) "usage: armmon run tools/compile-scheme.scm SOURCE-DIR OUTPUT-DIR MODULE.scm ...\n")
  (exit 2))

(define source-dir (car args))
(define output-dir (cadr args))

(define (ensure-directory dir)
  (unless (file-exists? dir)
    (ensure-directory (dirname dir))
    (mkdir dir)))

(for-each
 (lambda (module)
   (let* ((source (string-append source-dir "/" module))
          (output (string-append output-dir "/" (substring module 0 (- (string-length module) 4)) ".go")))
     (ensure-directory (dirname output))
     (catch #t
       (lambda () (compile-file source #:output-file output #:opts %auto-compilation-options))
       (lambda (key . rest)
         (format (current-error-port) "compile-scheme: ~a: ~a ~s\n" source key rest)
         (exit 1)))))
 (cddr args))

;;; (armmon shell): what the armmon command line needs around user code: one-line error messages and the REPL.
(define-module (armmon shell)
  #:use-module (armmon core)
  #:use-module ((armmon primitives) #:select (%bounded-write))
  #:use-module (ice-9 match)
  #:use-module (system repl repl)
  #:export (error->line armmon-repl install-interrupt-handler))

(define (install-interrupt-handler)
  "Ctrl-C (SIGINT) stops the running motion at its next controller cycle, then interrupts the Scheme code."
  (sigaction SIGINT (lambda (signal) (abort-motion!) (throw 'user-interrupt "Ctrl-C: the motion was stopped"))))

(define (error->line key args)
  "A one-line description of a Guile error: its key, the procedure and the reason."
  (match args
    (((? (lambda (s) (or (not s) (symbol? s) (string? s))) subr) (? string? message) (? list? fargs) . _)
     (format #f "error (~a) in ~a: ~a" key (or subr "?")
             (catch #t (lambda () (apply simple-format #f message fargs)) (lambda _ message))))
    (("Ctrl-C: the motion was stopped") "interrupted: Ctrl-C stopped the motion")
    (_ (format #f "error (~a): ~a" key (%bounded-write args)))))

(define (history-file)
  (string-append (or (getenv "HOME") ".") "/.armmon_history"))

(define (armmon-repl)
  "The interactive shell: readline and a history kept in ~/.armmon_history when on a terminal; Ctrl-C stops the
current motion and keeps the session."
  (define readline-interface
    (and (isatty? (current-input-port))
         (false-if-exception (resolve-interface '(ice-9 readline)))))
  (define (readline-call name . args)
    (when readline-interface
      (false-if-exception (apply (module-ref readline-interface name) args))))
  (readline-call 'activate-readline)
  (when (file-exists? (history-file)) (readline-call 'read-history (history-file)))
  (install-interrupt-handler)
  (display ";; armmon: the Sandia arm monitor on a simulated PUMA 560. ,q to leave; (help mcomply) for a procedure.\n")
  (dynamic-wind
    (lambda () #f)
    start-repl
    (lambda () (readline-call 'write-history (history-file)))))

;;; SPDX-License-Identifier: Apache-2.0
;;; (armmon shell): what the armmon command line needs around user code: one-line error messages and the REPL.
(define-module (armmon shell)
  #:use-module (armmon core)
  #:use-module (armmon help)
  #:use-module ((armmon primitives) #:select (%bounded-write %motion-waiting? %last-completion))
  #:use-module (ice-9 format)
  #:use-module (ice-9 match)
  #:use-module (ice-9 rdelim)
  #:use-module (system repl repl)
  #:use-module ((system repl common) #:select (repl-default-option-set!))
  #:export (error->line armmon-repl install-interrupt-handler run-script repl-decimals for-display))

(define (install-interrupt-handler)
  "Ctrl-C (SIGINT) stops the running motion at its next controller cycle, then interrupts the Scheme code."
  (sigaction SIGINT (lambda (signal) (abort-motion!) (throw 'user-interrupt "Ctrl-C: the motion was stopped"))))

(define (install-repl-interrupt-handler)
  "Ctrl-C in the REPL: during a motion, stops it at its next controller cycle and answers, at the same prompt, with
its completion (reason abort) and where the tool stopped; otherwise interrupts the Scheme code."
  (sigaction SIGINT
    (lambda (signal)
      (abort-motion!)
      (if (%motion-waiting?)
          ;; To the REPL's prompt around the evaluation: its handler calls this procedure, and the REPL prints what
          ;; it returns. By then the wait has unwound and the motion has ended.
          (abort-to-prompt (default-prompt-tag)
                           (lambda (k)
                             (let ((p (pose-position (tool-pose))))
                               (format #t ";; Ctrl-C stopped the motion: the tool is at (~,2f ~,2f ~,2f) mm, at ~,3f s\n"
                                       (vector-ref p 0) (vector-ref p 1) (vector-ref p 2) (sim-time)))
                             (%last-completion)))
          (throw 'user-interrupt "Ctrl-C: the motion was stopped")))))

(define (error->line key args)
  "A one-line description of a Guile error: its key, the procedure and the reason."
  (match args
    (((? string? message)) (=> next) (if (eq? key 'script-error) message (next)))
    ((subr (? string? message) ((? symbol? name)) . _)
     (=> next)
     (if (eq? key 'unbound-variable)
         (format #f "error (~a)~a: ~a~a" key (if subr (format #f " in ~a" subr) "") (simple-format #f message name)
                 (did-you-mean name))
         (next)))
    (((? (lambda (s) (or (not s) (symbol? s) (string? s))) subr) (? string? message) (? list? fargs) . _)
     (format #f "error (~a)~a: ~a" key (if subr (format #f " in ~a" subr) "")
             (catch #t (lambda () (apply simple-format #f message fargs)) (lambda _ message))))
    (("Ctrl-C: the motion was stopped") "interrupted: Ctrl-C stopped the motion")
    (_ (format #f "error (~a): ~a" key (%bounded-write args)))))

;;; How the REPL shows values: inexact reals rounded to a few decimals and tiny ones as 0, so a pose reads as
;;; poses do on paper. Only the printing: the value (and $N) keep full precision, and so do display, write,
;;; scripts, eval and TCP replies.

(define %decimals 4)

(define* (repl-decimals #:optional (n *unspecified*))
  "(repl-decimals [N]): how many decimals the REPL shows of an inexact number (default 4; magnitudes below half the
last decimal show as 0). (repl-decimals #f) shows full precision. Returns the setting before; without N, the
setting. The value itself always keeps full precision: (write X) shows it."
  (let ((before %decimals))
    (unless (unspecified? n)
      (unless (or (not n) (and (exact-integer? n) (<= 0 n 17)))
        (scm-error 'wrong-type-arg 'repl-decimals "argument 1: expected #f or an integer 0..17, got ~s" (list n) #f))
      (set! %decimals n))
    before))

(define (round-real x decimals)
  (let ((scale (expt 10 decimals)))
    (if (or (not (finite? x)) (> (abs x) 1e15))
        x
        (let ((r (/ (round (* x scale)) scale)))
          (if (zero? r) 0.0 r)))))

(define (for-display value)
  "VALUE with every inexact real inside it (pairs, vectors) rounded as the REPL shows it; everything else shared."
  (let ((budget 100000))
    (let walk ((v value) (depth 0))
      (set! budget (- budget 1))
      (cond ((or (not %decimals) (< budget 0) (> depth 200)) v)
            ((and (real? v) (inexact? v)) (round-real v %decimals))
            ((pair? v) (cons (walk (car v) (+ depth 1)) (walk (cdr v) (+ depth 1))))
            ((vector? v) (list->vector (map (lambda (x) (walk x (+ depth 1))) (vector->list v))))
            (else v)))))

(define (repl-printer repl value)
  (display (%bounded-write (for-display value)))
  (newline))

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
  (install-repl-interrupt-handler)
  (repl-default-option-set! 'print repl-printer)
  ;; An unbound variable names the nearest defined ones.
  (set-exception-printer!
   'unbound-variable
   (lambda (port key args default-printer)
     (match args
       ((subr (? string? message) ((? symbol? name)) . _)
        (when subr (format port "In procedure ~a: " subr))
        (format port "~a~a" (simple-format #f message name) (did-you-mean name)))
       (_ (default-printer)))))
  (display ";; armmon: the Sandia arm monitor on a simulated PUMA 560. ,q to leave; (help mcomply) for a procedure, (help) to start.\n")
  (dynamic-wind
    (lambda () #f)
    start-repl
    (lambda () (readline-call 'write-history (history-file)))))

;;; Scripts: read and evaluated form by form, so an error says where (file:line:column of the top-level form it
;;; happened in) and what (the form); an unclosed form is reported where it starts.

(define (skip-blanks port)
  "Skips whitespace and ; comments; returns the next character (or the end of file)."
  (let loop ()
    (let ((c (peek-char port)))
      (cond ((eof-object? c) c)
            ((char-whitespace? c) (read-char port) (loop))
            ((char=? c #\;) (read-line port) (loop))
            (else c)))))

(define (form->text form)
  (let ((text (%bounded-write form)))
    (if (> (string-length text) 100) (string-append (substring text 0 100) " ...") text)))

(define (script-error fmt . args)
  (throw 'script-error (apply format #f fmt args)))

(define (run-script file)
  "Loads the script FILE as `load` does, form by form in the current module. An error becomes a `script-error`
whose message is `FILE:LINE:COLUMN: ERROR` and the offending top-level form; (exit N) and Ctrl-C pass through."
  (define port
    (catch 'system-error
      (lambda () (open-input-file file))
      (lambda (key subr message args rest)
        (script-error "~a: ~a" file (if (pair? rest) (strerror (car rest)) message)))))
  (define (where line column) (format #f "~a:~a:~a" file (+ line 1) (+ column 1)))
  (let loop ()
    (skip-blanks port)
    (let* ((line (port-line port))
           (column (port-column port))
           (form (catch 'read-error
                   (lambda () (read port))
                   (lambda (key subr message args rest)
                     (let ((text (catch #t (lambda () (apply simple-format #f message args)) (lambda _ message))))
                       (if (string-contains text "end of input")
                           (script-error "~a: error (read-error): this form is never closed (the file ends inside it)"
                                         (where line column))
                           (script-error "error (read-error): ~a" text)))))))
      (unless (eof-object? form)
        (catch #t
          (lambda () (primitive-eval form))
          (lambda (key . args)
            (if (memq key '(quit user-interrupt script-error))
                (apply throw key args)
                (script-error "~a: ~a\n  in ~a" (where line column) (error->line key args) (form->text form)))))
        (loop))))
  (close-port port))

# SPDX-License-Identifier: Apache-2.0
"""Helpers for the server's end-to-end tests: start `armmon serve` on an ephemeral loopback port, talk to it over
real sockets, read replies as S-expressions. Python's standard library only, so the protocol is exercised by a
client that shares no code with armmon's own (docs/protocol.md)."""

import os
import re
import select
import signal
import socket
import subprocess
import sys
import time


class Symbol(str):
    def __repr__(self):
        return "Symbol(%s)" % str.__repr__(self)


class Opaque(str):
    """A printed object with no read syntax, #<...>."""


class Pair:
    """A dotted pair (a . b), as in the alists of replies."""

    def __init__(self, car, cdr):
        self.car, self.cdr = car, cdr

    def __repr__(self):
        return "(%r . %r)" % (self.car, self.cdr)


def parse(text):
    """Reads one S-expression of a reply: lists (Python lists; a dotted list ends in a Pair), vectors (tuples),
    symbols, strings, numbers, #t/#f, #<...> (Opaque)."""
    pos = 0

    def skip():
        nonlocal pos
        while pos < len(text) and text[pos] in " \t\r\n":
            pos += 1

    def datum():
        nonlocal pos
        skip()
        c = text[pos]
        if c in "([":
            pos += 1
            items = []
            while True:
                skip()
                if text[pos] in ")]":
                    pos += 1
                    return items
                if text[pos] == "." and text[pos + 1] in " \t\n":
                    pos += 1
                    tail = datum()
                    skip()
                    pos += 1  # the closer
                    if len(items) == 1:
                        return Pair(items[0], tail)
                    return items[:-1] + [Pair(items[-1], tail)]
                items.append(datum())
        if text.startswith("#(", pos):
            pos += 2
            items = []
            while True:
                skip()
                if text[pos] == ")":
                    pos += 1
                    return tuple(items)
                items.append(datum())
        if text.startswith("#<", pos):
            depth, start = 0, pos
            while True:
                if text[pos] == "<":
                    depth += 1
                elif text[pos] == ">":
                    depth -= 1
                    if depth == 0:
                        pos += 1
                        return Opaque(text[start:pos])
                pos += 1
        if c == '"':
            pos += 1
            out = []
            while text[pos] != '"':
                if text[pos] == "\\":
                    pos += 1
                    e = text[pos]
                    if e == "x":
                        end = text.index(";", pos)
                        out.append(chr(int(text[pos + 1:end], 16)))
                        pos = end
                    else:
                        out.append({"n": "\n", "t": "\t", "r": "\r"}.get(e, e))
                else:
                    out.append(text[pos])
                pos += 1
            pos += 1
            return "".join(out)
        if c == "'":
            pos += 1
            return [Symbol("quote"), datum()]
        start = pos
        while pos < len(text) and text[pos] not in " \t\r\n()[]\"":
            pos += 1
        token = text[start:pos]
        if token in ("#t", "#true"):
            return True
        if token in ("#f", "#false"):
            return False
        try:
            return int(token)
        except ValueError:
            pass
        try:
            return float(token.replace("+inf.0", "inf").replace("-inf.0", "-inf").replace("+nan.0", "nan"))
        except ValueError:
            return Symbol(token)

    value = datum()
    return value


def alist(value):
    """A parsed alist as a dict of symbol name -> value."""
    out = {}
    for entry in value:
        if isinstance(entry, Pair):
            out[str(entry.car)] = entry.cdr
        elif isinstance(entry, list) and entry:
            out[str(entry[0])] = entry[1:]
    return out


def rss_kb(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return 0
    return 0


def children(pid):
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as f:
                fields = f.read().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(entry))
        except (OSError, IndexError, ValueError):
            pass
    return out


class Server:
    """`armmon serve --port 0 ...` in a directory of its own; stop() or the context's end kills it."""

    def __init__(self, armmon, *args, cwd=None, pace="fast", timeout=20):
        self.cwd = cwd
        command = [armmon, "serve", "--port", "0", "--pace", pace] + list(args)
        env = dict(os.environ, GUILE_AUTO_COMPILE="0")
        self.process = subprocess.Popen(command, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, env=env)
        self.pid = self.process.pid
        deadline = time.time() + timeout
        line = b""
        while time.time() < deadline:
            ready, _, _ = select.select([self.process.stdout], [], [], 0.5)
            if ready:
                line = self.process.stdout.readline()
                break
            if self.process.poll() is not None:
                break
        m = re.match(rb"listening on ([0-9.]+):(\d+)", line)
        if not m:
            _, err = self.stop()
            raise RuntimeError("the server did not start: %r %r" % (line, err))
        self.host, self.port = m.group(1).decode(), int(m.group(2))

    def client(self, **kwargs):
        return Client(self.port, **kwargs)

    def alive(self):
        return self.process.poll() is None

    def rss_kb(self):
        return rss_kb(self.pid)

    def sandbox_pids(self):
        return children(self.pid)

    def stop(self, sig=signal.SIGTERM, timeout=15):
        """Sends sig, waits; returns (exit status, stderr)."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        err = self.process.stderr.read().decode(errors="replace")
        self.process.stdout.close()
        self.process.stderr.close()
        return self.process.returncode, err

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.process.poll() is None or not self.process.stdout.closed:
            self.stop()


class Client:
    """A connection over TCP, from source (an address of this machine) if given, or to the Unix socket at unix."""

    def __init__(self, port, host="127.0.0.1", timeout=30, source=None, unix=None):
        if unix:
            self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self.sock.settimeout(timeout)
            self.sock.connect(unix)
        else:
            self.sock = socket.create_connection((host, port), timeout=timeout,
                                                 source_address=(source, 0) if source else None)
            self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buffer = b""
        self.events = []
        self.timeout = timeout

    def send(self, text):
        self.sock.sendall(text.encode() if isinstance(text, str) else text)

    def line(self, timeout=None):
        """The next line the server sent, as text; None when the connection ended."""
        deadline = time.time() + (timeout if timeout is not None else self.timeout)
        while b"\n" not in self.buffer:
            left = deadline - time.time()
            if left <= 0:
                raise TimeoutError("no reply within the time limit")
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(65536)
            except (ConnectionResetError, BrokenPipeError):
                chunk = b""
            if not chunk:
                return None
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line.decode()

    def reply(self, timeout=None):
        """The next reply, skipping (and keeping) events."""
        while True:
            line = self.line(timeout)
            if line is None or not line.startswith("(event "):
                return line
            self.events.append(line)

    def request(self, expr, timeout=None):
        self.send(expr + "\n")
        return self.reply(timeout)

    def value(self, expr, timeout=None):
        """The VALUE of an (ok VALUE) reply, parsed; raises on an error reply."""
        reply = self.request(expr, timeout)
        parsed = parse(reply)
        if parsed[0] != "ok":
            raise RuntimeError("%s -> %s" % (expr, reply))
        return parsed[1]

    def close(self):
        self.sock.close()


failures = []
passes = []


def wait_for(predicate, timeout=20, poll=0.01):
    """predicate()'s first true value, asked every POLL seconds for up to TIMEOUT; None if it never was."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll)
    return None


def lines_until_close(client, timeout=30):
    """The lines the server sent until it closed the connection; None if it did not close within TIMEOUT."""
    lines = []
    try:
        while True:
            line = client.line(timeout=timeout)
            if line is None:
                return lines
            lines.append(line)
    except (TimeoutError, OSError):
        return None


def check(name, condition, detail=""):
    status = "ok  " if condition else "FAIL"
    print("%s %s%s" % (status, name, (": " + str(detail)) if detail and not condition else ""), flush=True)
    if not condition:
        failures.append(name)
    else:
        passes.append(name)


def error_key(reply):
    """The KEY of an (error KEY "message") reply, else None."""
    if reply is None:
        return None
    m = re.match(r"\(error ([^ ]+) ", reply)
    return m.group(1) if m else None


def finish():
    print("%d passed, %d failed" % (len(passes), len(failures)))
    if failures:
        print("failed: " + ", ".join(failures))
    sys.exit(1 if failures else 0)

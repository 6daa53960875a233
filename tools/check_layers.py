#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Fails when a lower library of armmon includes a higher one (design §1: no arrow runs up).

    tools/check_layers.py ROOT      check the tree at ROOT (the repository); prints "ok: ..." or every violation
    tools/check_layers.py --self-test   run the check on small temporary trees, each with one bad include, and
                                        fail unless it catches every one (and passes a clean tree)

The libraries and what each may include (project headers are written from the repository root, "daemon/control/
val_controller.h"):

    sim/             the Bullet cell                       sim
    protocol/        bytes, S-expression framing, channel  protocol
    daemon/control/  VAL II, the arm monitor, the control thread, traces
                                                           sim, control
    daemon/guile/    the Scheme primitives and the shell   sim, protocol, control, guile
    daemon/server/   TCP sessions, control token, sandboxes
                                                           sim, protocol, control, guile, server
    daemon/view/     the browser's 3-D view: HTTP and WebSocket, scene and frames, trace replays
                                                           sim, control, view
    daemon/cli/      the command line                      everything

server sits above guile, not beside it: a client's sandbox process runs Guile (sandbox_worker uses the shell and
the primitives, sandbox_support prints replies with the bounded writer), and the robot calls it sends back run
on the real primitives (server_robot). guile knows nothing of the server. protocol knows no Scheme; guile may
use it (it is not above guile), control may not (control knows nothing of sockets). Library code never includes
tests/. Every file of daemon/ lives in one of its five folders. view sits beside guile and server, on control: it
reads the control thread's world through its own step observer and knows no Scheme.

System headers are checked too: no <libguile.h> below guile or in view (sim, protocol, control, view), and no Asio or socket
header in sim, control or guile.
"""
import os
import re
import sys
import tempfile

LIBRARIES = {  # folder -> (name, the libraries it may include)
    "sim": ("sim", {"sim"}),
    "protocol": ("protocol", {"protocol"}),
    "daemon/control": ("control", {"sim", "control"}),
    "daemon/guile": ("guile", {"sim", "protocol", "control", "guile"}),
    "daemon/server": ("server", {"sim", "protocol", "control", "guile", "server"}),
    "daemon/view": ("view", {"sim", "control", "view"}),
    "daemon/cli": ("cli", {"sim", "protocol", "control", "guile", "server", "view", "cli"}),
}
NAME_OF_FOLDER = {folder: name for folder, (name, _) in LIBRARIES.items()}
# System headers a library may not include: (pattern, what it means, the libraries it is kept out of).
FORBIDDEN_SYSTEM = [
    (re.compile(r"^libguile"), "Guile", {"sim", "protocol", "control", "view"}),
    (re.compile(r"^(boost/asio|asio|sys/socket\.h|netinet/|arpa/inet\.h)"), "sockets", {"sim", "control", "guile"}),
]
SOURCE_SUFFIXES = (".h", ".hh", ".hpp", ".cc", ".cpp")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


def library_of_include(path):
    """The library a project include names ("daemon/guile/shell.h" -> guile), "?" for an unknown daemon/ path,
    "tests" for a test helper, None for anything else (a system or third-party header)."""
    parts = path.split("/")
    if parts[0] in ("sim", "protocol") and len(parts) > 1:
        return parts[0]
    if parts[0] == "daemon":
        return NAME_OF_FOLDER.get("/".join(parts[:2]), "?")
    if parts[0] == "tests":
        return "tests"
    return None


def sources_under(directory):
    for here, dirs, files in os.walk(directory):
        dirs.sort()
        for name in sorted(files):
            if name.endswith(SOURCE_SUFFIXES):
                yield os.path.join(here, name)


def check(root):
    """Returns (number of files checked, violations as 'path:line: message')."""
    violations = []
    checked = 0
    daemon = os.path.join(root, "daemon")
    if os.path.isdir(daemon):
        for name in sorted(os.listdir(daemon)):
            path = os.path.join(daemon, name)
            if os.path.isfile(path) and name.endswith(SOURCE_SUFFIXES):
                violations.append(f"daemon/{name}:1: not in a library folder ({', '.join(sorted(LIBRARIES))})")
            elif os.path.isdir(path) and f"daemon/{name}" not in LIBRARIES:
                violations.append(f"daemon/{name}/: not a library folder ({', '.join(sorted(LIBRARIES))})")
    for folder, (name, allowed) in LIBRARIES.items():
        for path in sources_under(os.path.join(root, folder)):
            checked += 1
            where = os.path.relpath(path, root)
            with open(path, encoding="utf-8", errors="replace") as f:
                for number, line in enumerate(f, 1):
                    match = INCLUDE.match(line)
                    if not match:
                        continue
                    included = match.group(2)
                    target = library_of_include(included)
                    if target is not None and target not in allowed:
                        if target == "?":
                            why = "no library lives there"
                        else:
                            why = f"{name} may include only {', '.join(sorted(allowed))}"
                        violations.append(f"{where}:{number}: {name} includes \"{included}\" ({why})")
                    for pattern, what, kept_out in FORBIDDEN_SYSTEM:
                        if name in kept_out and pattern.match(included):
                            violations.append(f"{where}:{number}: {name} includes <{included}> ({name} knows "
                                              f"nothing of {what})")
    return checked, violations


def run(root):
    checked, violations = check(root)
    for v in violations:
        print(v)
    if violations:
        print(f"FAILED: {len(violations)} include(s) against the layers in {checked} files")
        return 1
    print(f"ok: {checked} files in {len(LIBRARIES)} libraries, no include runs up")
    return 0


# --- self-test ------------------------------------------------------------------------------------------------

def clean_tree(root):
    """One file per library, each including everything it may (project and system headers)."""
    headers = {"sim": "sim/cell.h", "protocol": "protocol/channel.h", "control": "daemon/control/trace.h",
               "guile": "daemon/guile/shell.h", "server": "daemon/server/server.h", "view": "daemon/view/view_server.h",
               "cli": "daemon/cli/serve.h"}
    for folder, (name, allowed) in LIBRARIES.items():
        os.makedirs(os.path.join(root, folder), exist_ok=True)
        lines = [f'#include "{headers[lib]}"' for lib in sorted(allowed)]
        if name not in ("sim", "protocol", "control", "view"):
            lines.append("#include <libguile.h>")
        if name in ("protocol", "server", "view", "cli"):
            lines.append("#include <boost/asio.hpp>")
        lines.append('#include "Eigen/Core"')
        with open(os.path.join(root, folder, f"{name}_file.cc"), "w") as f:
            f.write("\n".join(lines) + "\n")
    return headers


def self_test():
    failures = []
    cases = 0
    with tempfile.TemporaryDirectory() as root:
        headers = clean_tree(root)
        _, violations = check(root)
        cases += 1
        if violations:
            failures.append(f"the clean tree failed: {violations}")
    everything = set(headers)
    bad_cases = []
    for folder, (name, allowed) in LIBRARIES.items():
        for target in sorted(everything - allowed):
            bad_cases.append((folder, f'#include "{headers[target]}"', f"{name} includes \"{headers[target]}\""))
        bad_cases.append((folder, '#include "tests/control/world_runner.h"', "includes \"tests/"))
    for folder, (name, _) in LIBRARIES.items():
        for pattern_text, header, kept_out in (("Guile", "libguile.h", {"sim", "protocol", "control", "view"}),
                                               ("sockets", "sys/socket.h", {"sim", "control", "guile"}),
                                               ("sockets", "boost/asio.hpp", {"sim", "control", "guile"})):
            if name in kept_out:
                bad_cases.append((folder, f"#include <{header}>", f"nothing of {pattern_text}"))
    bad_cases.append(("daemon/cli", '#include "daemon/shell.h"', "no library lives there"))
    bad_cases.append(("daemon/control", '  #  include "daemon/guile/shell.h"', "control includes"))
    for folder, line, expected in bad_cases:
        cases += 1
        with tempfile.TemporaryDirectory() as root:
            clean_tree(root)
            with open(os.path.join(root, folder, "bad.h"), "w") as f:
                f.write(f"#pragma once\n{line}\n")
            _, violations = check(root)
            if not any(v.startswith(f"{folder}/bad.h:2:") and expected in v for v in violations):
                failures.append(f"not caught: {line!r} in {folder} (got {violations})")
    for stray in ("daemon/stray.cc", "daemon/misc/stray.cc"):
        cases += 1
        with tempfile.TemporaryDirectory() as root:
            clean_tree(root)
            os.makedirs(os.path.dirname(os.path.join(root, stray)), exist_ok=True)
            with open(os.path.join(root, stray), "w") as f:
                f.write("int x;\n")
            _, violations = check(root)
            if not any("not" in v and "library folder" in v for v in violations):
                failures.append(f"not caught: a file at {stray} (got {violations})")
    for failure in failures:
        print(failure)
    if failures:
        print(f"FAILED: {len(failures)} of {cases} self-test cases")
        return 1
    print(f"ok: {cases} self-test cases (a clean tree passes, every bad include fails)")
    return 0


def main(argv):
    if argv == ["--self-test"]:
        return self_test()
    if len(argv) == 1 and not argv[0].startswith("-"):
        return run(argv[0])
    print(__doc__.split("\n\n")[1], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

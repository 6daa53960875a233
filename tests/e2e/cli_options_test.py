#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The command line, GNU style: every option a subcommand's parser accepts is in its --help (read from the parsers'
sources), --opt=value works, --version, and a usage error has one format and exit status 2 with a "did you mean"
for a misspelt option. Usage: cli_options_test.py ARMMON SOURCE_DIR"""
import re, subprocess, sys

ARMMON, ROOT = sys.argv[1], sys.argv[2]
failed = passed = 0


def check(name, ok, detail=""):
    global failed, passed
    if ok:
        passed += 1
    else:
        failed += 1
        print("FAIL:", name, detail)


def run(*args):
    return subprocess.run([ARMMON] + list(args), capture_output=True, text=True, timeout=60)


def options_in(path, pattern=r'(?:a|args\[i\]) == "(--?[a-z][a-z-]*)"'):
    return set(re.findall(pattern, open(path).read()))


cell = set(re.findall(r'"(--[a-z-]+)"', re.search(r"kCellOptions = \{([^}]*)\}",
                                                    open(ROOT + "/daemon/cli/main.cc").read()).group(1)))
check("the cell options were found", len(cell) == 22, str(cell))
accepted = {
    "repl": cell | {"--connect", "--quiet"},
    "run": cell,
    "eval": cell,
    "serve": cell | options_in(ROOT + "/daemon/cli/serve.cc"),
    "client": options_in(ROOT + "/daemon/cli/client.cc"),
    "bench": options_in(ROOT + "/daemon/cli/bench.cc"),
    "plot": options_in(ROOT + "/daemon/cli/plot.cc"),
    "insert": options_in(ROOT + "/daemon/cli/insert_command.cc") - {"--help", "-h"},
}
for command, options in accepted.items():
    check(command + ": options found in its parser", len(options) > 0)
    help_text = run(command, "--help")
    check(command + " --help exits 0", help_text.returncode == 0, help_text.stderr)
    for option in sorted(options):
        check("%s --help names %s" % (command, option), re.search(re.escape(option) + r"\b", help_text.stdout),
              help_text.stdout)

# One format and exit 2 for a usage error, with the nearest option (insert keeps its own format for now).
for command, wrong, right in [("repl", "--pcae", "--pace"), ("run", "--sed", "--seed"), ("eval", "--trails", "--trace"),
                              ("serve", "--prot", "--port"), ("client", "--hots", "--host"),
                              ("bench", "--secs", "--seconds"), ("plot", "--titel", "--title")]:
    r = run(command, wrong, "1")
    check(command + ": exit 2 for an unknown option", r.returncode == 2, str(r.returncode))
    check(command + ": one format", re.fullmatch(r"armmon %s: .* \(armmon %s --help\)\n" % (command, command), r.stderr),
          r.stderr)
    check(command + ": did you mean", "did you mean %s?" % right in r.stderr, r.stderr)
r = run("evl", "1")
check("an unknown command suggests the nearest", r.returncode == 2 and "did you mean eval?" in r.stderr, r.stderr)
r = run("eval", "--timing", "sometimes", "1")
check("a bad value: the same format", r.returncode == 2 and
      re.fullmatch(r"armmon eval: --timing: .* \(armmon eval --help\)\n", r.stderr), r.stderr)

# --opt=value as --opt value; a script's own arguments are left alone.
r = run("eval", "--pace=fast", "--seed=7", "(assq-ref (cell-info) 'seed)")
check("--opt=value", r.returncode == 0 and r.stdout.strip() == "7", r.stdout + r.stderr)
r = run("eval", "--seed", "7", "(assq-ref (cell-info) 'seed)")
check("--opt value", r.returncode == 0 and r.stdout.strip() == "7", r.stdout + r.stderr)
r = run("--version")
check("--version", r.returncode == 0 and re.fullmatch(r"armmon \d+\.\d+\.\d+\n", r.stdout), r.stdout)

print("%d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""armmon view: a committed short trace replayed in headless Chromium (the slider reaches its end, no console
errors), one still through --snapshot, and bad input (an unknown file, a malformed trace, a port in use) answered
with one clear line each.

    test_view_replay.py ARMMON TRACE.csv"""

import json
import math
import os
import re
import socket
import subprocess
import sys
import tempfile
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "serve"))
from armmon_server import check, finish  # noqa: E402
from browser import Chromium, decode_png, region_stats  # noqa: E402

BACKGROUND = (0x2B, 0x30, 0x38)


def one_line_error(armmon, args, expect, name):
    r = subprocess.run([armmon] + args, capture_output=True, text=True, timeout=60)
    lines = r.stderr.strip().splitlines()
    check("%s: exit 1, one line (%s)" % (name, r.stderr.strip()),
          r.returncode == 1 and len(lines) == 1 and re.search(expect, lines[0]) is not None, (r.returncode, r.stderr))


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def fk_mismatch(replay):
    """The largest distance (mm) between each frame's tool position and the FK of its joints (Corke's DH from
    the scene, written here afresh): the page draws the arm from those joints."""
    scene, frames = replay["scene"], replay["frames"]
    rows = lambda r: [r[0:4], r[4:8], r[8:12], [0, 0, 0, 1]]  # noqa: E731
    worst = 0.0
    for i in range(len(frames["t"])):
        X = rows(scene["X_W0"])
        for j, (d, a, alpha) in enumerate(scene["dh"]):
            q = math.radians(frames["q"][6 * i + j])
            ct, st, ca, sa = math.cos(q), math.sin(q), math.cos(alpha), math.sin(alpha)
            X = matmul(X, [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
        X = matmul(X, rows(scene["X_FT"]))
        tool = frames["X_WT"][12 * i:12 * i + 12]
        worst = max(worst, math.dist([X[0][3], X[1][3], X[2][3]], [tool[3], tool[7], tool[11]]))
    return worst


def main(armmon, trace):
    tmp = tempfile.mkdtemp(prefix="armmon-view-")
    # Bad input.
    one_line_error(armmon, ["view", os.path.join(tmp, "no-such.csv")], r"no-such\.csv: cannot open it: No such file",
                   "an unknown trace file")
    bad = os.path.join(tmp, "bad.csv")
    with open(trace) as f:
        lines = f.read().splitlines()
    row = next(i for i, l in enumerate(lines) if l and l[0].isdigit())
    with open(bad, "w") as f:
        f.write("\n".join(lines[:row + 2] + ["1.25,44,0.5"] + lines[row + 2:]) + "\n")
    one_line_error(armmon, ["view", bad], r"bad\.csv:%d: expected 44 comma-separated numbers, got 3" % (row + 3),
                   "a malformed row")
    notes = os.path.join(tmp, "notes.csv")
    with open(notes, "w") as f:
        f.write("a,b,c\n1,2,3\n")
    one_line_error(armmon, ["view", notes], r"not an armmon trace", "a CSV that is no trace")
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen(1)
    port = taken.getsockname()[1]
    one_line_error(armmon, ["view", trace, "--port", str(port)], r"cannot listen on 127\.0\.0\.1:%d for the view: "
                   r"Address already in use" % port, "armmon view on a port in use")
    one_line_error(armmon, ["serve", "--port", "0", "--view", str(port)],
                   r"cannot listen on 127\.0\.0\.1:%d for the view: Address already in use" % port,
                   "armmon serve --view on a port in use")
    taken.close()

    # The still.
    still = os.path.join(tmp, "still.png")
    r = subprocess.run([armmon, "view", trace, "--snapshot", "2.5", "--out", still, "--size", "800x600"],
                       capture_output=True, text=True, timeout=180)
    check("--snapshot writes the picture", r.returncode == 0 and os.path.exists(still), r.stderr)
    if os.path.exists(still):
        with open(still, "rb") as f:
            image = decode_png(f.read())
        differ, total = region_stats(image, (200, 100, 600, 400), BACKGROUND)
        check("the still shows the cell (%.0f %% of its middle drawn)" % (100.0 * differ / total), differ > 0.1 * total)

    # The replay in a browser.
    view = subprocess.Popen([armmon, "view", trace, "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    browser = None
    try:
        m = re.match(r"view on http://([0-9.]+):(\d+)/", view.stdout.readline())
        check("armmon view serves", m is not None)
        replay = json.loads(urllib.request.urlopen("http://127.0.0.1:%s/replay.json" % m.group(2), timeout=30).read())
        worst = fk_mismatch(replay)
        check("the replay's joints (IK of each row) put the tool where the trace says (worst %.4f mm)" % worst,
              worst < 0.01)
        browser = Chromium()
        browser.navigate("http://127.0.0.1:%s/" % m.group(2))
        browser.wait_for("document.body.dataset.ready === '1'", timeout=90)
        check("the slider starts at 0", browser.data("slider") == "0", browser.data("slider"))
        browser.evaluate("armmonView.play(4)")
        browser.wait_for("document.body.dataset.sliderAtEnd === '1'", timeout=120)
        check("the slider reaches its end", browser.data("slider") == "1000")
        check("the last frame is the trace's last time", abs(float(browser.data("t")) - float(browser.data("end"))) < 1e-3,
              (browser.data("t"), browser.data("end")))
        check("the replay's status gives the completion's reason", browser.data("reason") == "force",
              browser.data("reason"))
        check("no console errors", not browser.errors, browser.errors)
    finally:
        if browser:
            browser.close()
        view.terminate()
        view.wait(15)
    check("armmon view stops on SIGTERM", view.returncode == 0, view.returncode)

    # A strategy's stages (set-stage!) go into the trace as `# stage` lines and come back in the replay.
    script = os.path.join(tmp, "stages.scm")
    with open(script, "w") as f:
        f.write("(set-stage! 'approach)\n(mcomply #(0 0 0 0 0 0) #(0 0 5 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.3)\n"
                "(set-stage! 'orient-1)\n(mcomply #(0 0 0 0 0 0) #(0 0 5 0 0 0) #(0 0 0 0 0 0) #(0 0 0 0 0 0) #:timeout 0.3)\n"
                "(set-stage! #f)\n")
    staged = os.path.join(tmp, "stages.csv")
    r = subprocess.run([armmon, "run", "--trace", staged, script], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, GUILE_AUTO_COMPILE="0"))
    check("a staged script's trace is written", r.returncode == 0, r.stderr)
    view = subprocess.Popen([armmon, "view", staged, "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    browser = None
    try:
        port = re.match(r"view on http://([0-9.]+):(\d+)/", view.stdout.readline()).group(2)
        replay = json.loads(urllib.request.urlopen("http://127.0.0.1:%s/replay.json" % port, timeout=30).read())
        names = [st["name"] for st in replay["stages"]]
        check("the replay has the trace's stages (%s)" % names, names == ["approach", "orient-1", ""])
        browser = Chromium()
        browser.navigate("http://127.0.0.1:%s/" % port)
        browser.wait_for("document.body.dataset.ready === '1'", timeout=90)
        seen = []
        for st in replay["stages"][:2]:
            browser.evaluate("armmonView.seek(%r)" % (st["t"] + 0.1))
            seen.append((browser.data("strategy"), browser.data("stage")))
        check("the replay's status shows each stage beside its command (%s)" % seen,
              seen == [("approach", "mcomply"), ("orient-1", "mcomply")])
        check("no console errors in the staged replay", not browser.errors, browser.errors)
    finally:
        if browser:
            browser.close()
        view.terminate()
        view.wait(15)
    finish()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

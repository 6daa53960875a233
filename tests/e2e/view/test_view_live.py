#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""armmon serve --view in a real headless Chromium: the page draws the cell (pixels where the arm and the block
are), an MCOMPLY presses the peg onto the hole's bottom over the daemon's TCP protocol, the force arrow is longer
in the second screenshot, the status line gives the completion's reason, and the console shows no errors.

    test_view_live.py ARMMON"""

import os
import re
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "serve"))
from armmon_server import Server, check, finish  # noqa: E402
from browser import Chromium, decode_png, region_stats  # noqa: E402

BACKGROUND = (0x2B, 0x30, 0x38)


def view_port(server):
    line = server.process.stdout.readline().decode()
    m = re.match(r"view on http://([0-9.]+):(\d+)/", line)
    if not m:
        raise RuntimeError("no view line: %r" % line)
    return int(m.group(2))


def save(png, name):
    """Keeps the screenshots where ARMMON_VIEW_SHOTS says (to look at them), else nowhere."""
    folder = os.environ.get("ARMMON_VIEW_SHOTS")
    if folder:
        with open(os.path.join(folder, name), "wb") as f:
            f.write(png)


def box(text):
    return tuple(int(v) for v in text.split(","))


def main(armmon):
    with Server(armmon, "--view", "0", "--scoring", "yes", "--timing", "ideal", pace="realtime",
                timeout=60) as server:
        port = view_port(server)
        browser = Chromium()
        try:
            browser.navigate("http://127.0.0.1:%d/" % port)
            browser.wait_for("Number(document.body.dataset.frames || 0) > 10", timeout=90)
            time.sleep(1)
            arrow1 = float(browser.data("forceArrow"))
            first = browser.screenshot()
            save(first, "first.png")
            first = decode_png(first)
            for name in ("armBox", "blockBox"):
                differ, total = region_stats(first, box(browser.data(name)), BACKGROUND)
                share = differ / max(1, total)
                check("the %s region is drawn (%.0f %% of %d px not background)" % (name, 100 * share, total),
                      total > 100 and share > (0.05 if name == "armBox" else 0.2))
            # Press: down at 10 mm/s, gain 1 (ideal timing: it settles at 10 N on the bottom); no force stop
            # (threshold 60 N): the timeout ends it.
            client = server.client(timeout=120)
            client.send("(mcomply #(1 1 1 .01 .01 .01) #(0 0 10 0 0 0) #(0 0 60 0 0 0) #(0 0 0 0 0 0) #:timeout 15)\n")
            browser.wait_for("Number(document.body.dataset.forceArrow || 0) > 15", timeout=90)
            time.sleep(0.5)
            arrow2 = float(browser.data("forceArrow"))
            stage = browser.data("stage")
            second = browser.screenshot()
            save(second, "second.png")
            second = decode_png(second)
            check("the force arrow is longer while pressing (%.1f mm, was %.1f mm)" % (arrow2, arrow1), arrow2 > arrow1 + 8)
            check("the stage shows the command", stage == "mcomply", stage)
            differ, total = region_stats(second, box(browser.data("blockBox")), BACKGROUND)
            check("the block is still drawn in the second screenshot", differ > 0.2 * total)
            reply = client.reply(timeout=120)
            check("the MCOMPLY ended", "reason" in str(reply), str(reply)[:200])
            reason = browser.wait_for("document.body.dataset.reason", timeout=30)
            check("the status line gives the completion's reason (%s)" % reason, reason == "timeout")
            check("no console errors", not browser.errors, browser.errors)
            client.close()
        finally:
            browser.close()
        check("the daemon is still serving", server.alive())
    finish()


if __name__ == "__main__":
    main(sys.argv[1])

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The view's server over raw sockets: the page's files over HTTP, the scene then frames over the WebSocket
(no ground truth without --scoring yes), clients that vanish mid-frame, a client that never reads (it drops
frames, the others keep theirs), and through it all the daemon keeps serving both the view and its protocol.

    test_view_socket.py ARMMON"""

import json
import math
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "serve"))
from armmon_server import Server, check, finish  # noqa: E402
from browser import WebSocket  # noqa: E402


def get(port, path):
    try:
        with urllib.request.urlopen("http://127.0.0.1:%d%s" % (port, path), timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def frames(ws, n):
    out = []
    while len(out) < n:
        m = json.loads(ws.recv())
        if m["type"] == "frame":
            out.append(m)
    return out


def messages_until(ws, predicate, timeout=150):
    """Messages up to the first frame for which predicate holds: (that frame or None, the messages' types). The
    wait is long: a sandbox (SCHED_IDLE) beside other work on two cores may take tens of seconds to start."""
    types = []
    deadline = time.time() + timeout
    while time.time() < deadline:
        m = json.loads(ws.recv())
        types.append(m["type"])
        if m["type"] == "frame" and predicate(m):
            return m, types
    return None, types


PRESS = "(mcomply #(1 1 1 .01 .01 .01) #(0 0 10 0 0 0) #(0 0 60 0 0 0) #(0 0 0 0 0 0) #:timeout %g)"


def main(armmon):
    with Server(armmon, "--view", "0", pace="realtime", timeout=60) as server:
        m = re.match(r"view on http://([0-9.]+):(\d+)/", server.process.stdout.readline().decode())
        check("serve prints the view's address", m is not None)
        port = int(m.group(2))
        status, page = get(port, "/")
        check("GET / is the page", status == 200 and b"three.min.js" in page and b"view.js" in page)
        status, three = get(port, "/three.min.js")
        check("three.js is served from the binary", status == 200 and len(three) > 100000 and b"REVISION" in three)
        check("an unknown path is 404", get(port, "/nope")[0] == 404)
        check("mode.json says live", json.loads(get(port, "/mode.json")[1])["mode"] == "live")

        a = WebSocket("127.0.0.1", port, "/ws")
        scene = json.loads(a.recv())
        check("the scene comes first", scene["type"] == "scene" and len(scene["dh"]) == 6, scene.get("type"))
        check("the scene has the peg's and the hole's outlines",
              len(scene["peg_outline"]) >= 3 and len(scene["hole_outline"]) >= 3)
        check("without --scoring the view has no truth", scene["truth"] is False)
        got = frames(a, 20)
        check("frames follow, in time order", all(got[i]["t"] <= got[i + 1]["t"] for i in range(19)))
        check("frames carry joints, pose and wrench", len(got[0]["q"]) == 6 and len(got[0]["X_WT"]) == 12
              and len(got[0]["wrench"]) == 6)
        check("without --scoring no frame has the true depth", all("depth" not in f for f in got))

        # A strategy's stage (set-stage!) reaches the frames beside the command's name; the press onto the bottom
        # makes contacts, which without --scoring never leave the daemon.
        press = server.client(timeout=120)
        press.send("(begin (set-stage! 'approach) %s)\n" % (PRESS % 6))
        staged, types = messages_until(a, lambda f: f["strategy"] == "approach" and f["stage"] == "mcomply")
        check("frames carry the strategy's stage while its command runs", staged is not None,
              types[-5:])
        pressed, types = messages_until(a, lambda f: abs(f["wrench"][2]) > 5)
        check("the press reaches the bottom", pressed is not None)
        check("without --scoring no frame has contact points or normals",
              pressed is not None and not any(k in pressed for k in ("points", "normal", "contacts", "X_WT_peg")),
              sorted(pressed or {}))
        check("the scene is sent once per connection (the cell never changes)", "scene" not in types)
        check("the press ended", "reason" in str(press.reply(timeout=120)))
        check("(set-stage! #f) answers the previous stage", press.request("(set-stage! #f)") == "(ok approach)")
        cleared, _ = messages_until(a, lambda f: f["strategy"] == "")
        check("and the frames' stage is cleared", cleared is not None)
        check("a bad stage name is one line of error",
              press.request("(set-stage! \"two words\")").startswith("(error out-of-range"))
        # A stage belongs to its controller: one that leaves takes its stage with it.
        check("a stage is set again", press.request("(set-stage! 'search)") == "(ok #f)")
        searching, _ = messages_until(a, lambda f: f["strategy"] == "search")
        check("and the frames show it", searching is not None)
        press.close()
        left, _ = messages_until(a, lambda f: f["strategy"] == "")
        check("a controller that leaves clears its stage", left is not None)
        successor = server.client(timeout=120)
        check("the next controller starts with no stage", successor.request("(set-stage! #f)") == "(ok #f)")
        successor.close()

        # Clients that vanish mid-message: the handshake, a few bytes of the scene, then a reset.
        for _ in range(5):
            s = socket.create_connection(("127.0.0.1", port), timeout=30)
            s.sendall(b"GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                      b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")
            head = b""
            while b"\r\n\r\n" not in head:
                head += s.recv(1)
            s.recv(7)  # part of the scene's frame
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            s.close()
        # A client that never reads, with a small receive buffer: its frames must be dropped, not queued.
        slow = socket.socket()
        slow.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        slow.connect(("127.0.0.1", port))
        slow.sendall(b"GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                     b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")
        deadline = time.time() + 60
        later = []
        while time.time() < deadline:
            later += frames(a, 30)
            stats = json.loads(get(port, "/stats")[1])
            if stats["frames_dropped"] > 0:
                break
        check("the reading client keeps getting frames", len(later) >= 30 and later[-1]["t"] > got[-1]["t"])
        check("the slow client's frames are dropped (%d)" % stats["frames_dropped"], stats["frames_dropped"] > 0)
        check("the vanished clients are gone (%d left)" % stats["clients"], stats["clients"] == 2, stats)
        b = WebSocket("127.0.0.1", port, "/ws")
        check("a new client gets the scene", json.loads(b.recv())["type"] == "scene")
        check("and frames", len(frames(b, 5)) == 5)
        client = server.client()
        check("the daemon's protocol still answers", client.request("(ping)") == "(ok pong)")
        client.close()
        slow.close()
        a.close()
        b.close()
        check("the daemon is still serving", server.alive())

    with Server(armmon, "--view", "0", "--scoring", "yes", pace="realtime", timeout=60) as server:
        port = int(re.match(r"view on http://[0-9.]+:(\d+)/", server.process.stdout.readline().decode()).group(1))
        ws = WebSocket("127.0.0.1", port, "/ws")
        scene = json.loads(ws.recv())
        f = frames(ws, 3)[-1]
        check("with --scoring yes the view shows the truth", scene["truth"] is True and "depth" in f and "X_WT_peg" in f)
        # Pressing onto the hole's bottom: every contact point (at most 16) with its normal, pushing the peg out
        # (up, out of the hole), at the peg's tip.
        press = server.client(timeout=120)
        press.send("(begin (set-stage! 'insert) %s)\n" % (PRESS % 6))
        seen = []
        def pressed_with_points(f):
            seen.append((round(f["t"], 3), len(f.get("points", [])), round(f["wrench"][2], 1), f.get("stage")))
            # A flat tip meets the bottom at one point or several: the arm holds it tilted by a few hundredths of a
            # degree (0.05 measured), which lifts the far rim 0.02 mm, and at the true friction of 0.3 the walls keep
            # it from levelling. So the check is that a frame carries every contact point there is, up to 16.
            return len(f.get("points", [])) >= 1 and abs(f["wrench"][2]) > 5
        touching, types = messages_until(ws, pressed_with_points)
        check("with --scoring yes frames carry the contact points", touching is not None,
              "last frames (t, points, fz, stage): %s" % seen[-8:])
        if touching:
            pts = touching["points"]
            tip_z = touching["X_WT_peg"][11]
            check("at most 16 points of 6 numbers each (%d)" % len(pts),
                  len(pts) == min(touching["contacts"], 16) and all(len(p) == 6 for p in pts))
            check("each normal is a unit vector", all(abs(math.sqrt(sum(c * c for c in p[3:])) - 1) < 1e-3 for p in pts))
            check("the bottom's normals push the peg up", any(p[5] > 0.9 for p in pts), [p[3:] for p in pts])
            check("the points are at the peg's tip (%s mm)" % [round(p[2] - tip_z, 2) for p in pts],
                  all(abs(p[2] - tip_z) < 3 for p in pts))
            check("and the strategy's stage with them", touching["strategy"] == "insert")
        check("one scene on this connection too", "scene" not in types)
        press.reply(timeout=120)
        press.close()
        ws.close()
    # armmon run --view: a local script's cell, with its truth; the view ends with the script.
    with tempfile.TemporaryDirectory() as tmp:
        script = os.path.join(tmp, "dwell.scm")
        with open(script, "w") as f:
            f.write("(dwell 4)\n(display \"done\\n\")\n")
        run = subprocess.Popen([armmon, "run", "--view", "0", "--pace", "realtime", script], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        m = re.match(r"armmon: view on http://[0-9.]+:(\d+)/", run.stderr.readline())
        check("armmon run --view prints the view's address", m is not None)
        ws = WebSocket("127.0.0.1", int(m.group(1)), "/ws")
        scene = json.loads(ws.recv())
        got = frames(ws, 10)
        check("armmon run --view sends the scene and frames, with the truth",
              scene["truth"] is True and len(got) == 10 and "depth" in got[-1])
        out, err = run.communicate(timeout=60)
        ws.close()
        check("the script runs to its end", run.returncode == 0 and out == "done\n", (run.returncode, out, err))
        # The oriented strategy's own stages: its approach, then its first orienting MCOMPLY, as the frames see them
        # (at real-time pace, so the view's 60 Hz sees every stage however late it connects).
        script = os.path.join(tmp, "stages.scm")
        with open(script, "w") as f:
            f.write("(use-modules (armmon strategy))\n"
                    "(define plan (strategy-plan (assq-ref (cell-info) 'peg)))\n"
                    "(define hole (locate-hole))\n"
                    "(approach plan hole)\n(orient-1 plan hole)\n(display \"done\\n\")\n")
        run = subprocess.Popen([armmon, "run", "--view", "0", "--pace", "realtime", "--peg", "triangle", script], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        m = re.match(r"armmon: view on http://[0-9.]+:(\d+)/", run.stderr.readline())
        ws = WebSocket("127.0.0.1", int(m.group(1)), "/ws")
        seen = []
        try:
            while True:
                f = json.loads(ws.recv())
                key = (f.get("strategy"), f.get("stage"))
                if f["type"] == "frame" and (not seen or seen[-1] != key):
                    seen.append(key)
        except (ConnectionError, OSError):
            pass  # the script ended: its view with it
        out, err = run.communicate(timeout=300)
        ws.close()
        check("the strategy's script ran", run.returncode == 0 and out == "done\n", (run.returncode, out, err[-300:]))
        strategies = [k[0] for k in seen]
        check("frames carry the strategy's stages as it runs (%s)" % seen,
              "approach" in strategies and "orient-1" in strategies
              and strategies.index("approach") < strategies.index("orient-1")
              and ("orient-1", "mcomply") in seen)
    finish()


if __name__ == "__main__":
    main(sys.argv[1])

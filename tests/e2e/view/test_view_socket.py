#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The view's server over raw sockets: the page's files over HTTP, the scene then frames over the WebSocket
(no ground truth without --scoring yes), clients that vanish mid-frame, a client that never reads (it drops
frames, the others keep theirs), and through it all the daemon keeps serving both the view and its protocol.

    test_view_socket.py ARMMON"""

import json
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
    finish()


if __name__ == "__main__":
    main(sys.argv[1])

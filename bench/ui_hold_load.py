#!/usr/bin/env python3
"""Times the operator's Hold and /api/state under hostile load.

Starts `doac sim --ui 127.0.0.1:0`-style missions need a known port, so it
picks a free one, opens IDLE connections that send nothing, HALF connections
whose request head never ends and SSE slow viewers that never read, then
times POST /api/hold and GET /api/state on fresh connections.

  bench/ui_hold_load.py build/doac [IDLE HALF SSE]
"""
import os, re, socket, statistics, subprocess, sys, tempfile, time

doac = sys.argv[1]
idle, half, sse = (int(x) for x in (sys.argv[2:5] if len(sys.argv) >= 5 else (200, 200, 8)))
s = socket.socket(); s.bind(("127.0.0.1", 0)); port = s.getsockname()[1]; s.close()
out = tempfile.mkdtemp()
proc = subprocess.Popen([doac, "sim", "--scenario", "herd", "--duration", "120",
                         "--ui", f"127.0.0.1:{port}", "--out", out],
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
token = None
for line in proc.stdout:
    m = re.search(r"token=([0-9a-f]{32})", line)
    if m:
        token = m.group(1)
        break
if not token:
    sys.exit("no token printed")

def conn(rcvbuf=0):
    c = socket.socket()
    if rcvbuf:
        c.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    c.connect(("127.0.0.1", port))
    return c

def timed(req):
    t0 = time.perf_counter()
    c = conn(); c.sendall(req.encode()); data = b""
    c.settimeout(30)
    while True:
        b = c.recv(65536)
        if not b: break
        data += b
        if b"\r\n\r\n" in data and req.startswith("GET"):
            head, _, body = data.partition(b"\r\n\r\n")
            m = re.search(rb"Content-Length: (\d+)", head, re.I)
            if m and len(body) >= int(m.group(1)): break
    c.close()
    return (time.perf_counter() - t0) * 1000, data.split(b"\r\n", 1)[0].decode()

held = []
for _ in range(idle): held.append(conn())
for _ in range(half):
    c = conn(); c.sendall(f"GET /api/state?token={token} HTTP/1.1\r\nHost: x\r\n".encode()); held.append(c)
for _ in range(sse):
    c = conn(1024); c.sendall(f"GET /api/events?token={token} HTTP/1.1\r\nHost: x\r\n\r\n".encode()); held.append(c)
hold = [timed(f"POST /api/hold HTTP/1.1\r\nHost: x\r\nX-Doac-Token: {token}\r\nContent-Length: 0\r\n\r\n") for _ in range(20)]
state = [timed(f"GET /api/state?token={token} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n") for _ in range(20)]
for c in held: c.close()
proc.terminate(); proc.wait()
for name, r in (("POST /api/hold", hold), ("GET /api/state", state)):
    ms = sorted(x[0] for x in r)
    print(f"{name}: {idle} idle, {half} half-sent, {sse} slow SSE: median {statistics.median(ms):.1f} ms, "
          f"max {ms[-1]:.1f} ms, answers {sorted(set(x[1] for x in r))}")

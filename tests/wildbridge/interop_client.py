#!/usr/bin/env python3
"""WildBridge interop: an independent client against doac's emulator.

Speaks the app's documented protocol (../shared/wildbridge.md) with Debian's
python3-requests, the way the app's own Python ground station does
(djiInterface.py: plain-text bodies, no Content-Type, one request per
connection, newline-delimited JSON telemetry read with json.loads): UDP
discovery, GET /config, take-off, enable virtual sticks, stream sticks,
read telemetry, land. So doac's client is not checked only against doac's
own emulator.

Usage: interop_client.py DOAC_BINARY WORK_DIR
Exit 0 pass, 1 fail, 77 skipped (python3-requests missing).
"""
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time

try:
    import requests
except ImportError:
    print("skipped: python3-requests is not installed (scripts/setup.sh installs it)")
    sys.exit(77)


class Telemetry(threading.Thread):
    """Reads the telemetry stream, keeps the newest record and counts repeats."""

    def __init__(self, host, port):
        super().__init__(daemon=True)
        self.sock = socket.create_connection((host, port), timeout=5)
        self.lock = threading.Lock()
        self.newest = {}
        self.lines = 0
        self.repeats = 0
        self.last = None
        self.stop = False

    def run(self):
        buf = b""
        while not self.stop:
            try:
                chunk = self.sock.recv(65536)
            except OSError:
                return
            if not chunk:
                return
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                rec = json.loads(line)  # as the app's client does (NaN accepted)
                with self.lock:
                    self.lines += 1
                    if line == self.last:
                        self.repeats += 1
                    self.last = line
                    self.newest = rec

    def get(self):
        with self.lock:
            return dict(self.newest)


def until(pred, timeout_s, what):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if pred():
            return
        threading.Event().wait(0.02)
    raise AssertionError("timed out waiting for " + what)


def main():
    doac, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    log_path = os.path.join(work, "app.log")
    log = open(log_path, "w")
    app = subprocess.Popen(
        [doac, "sim-vehicle", "--wildbridge", "127.0.0.1:0", "--telemetry-port", "0",
         "--discovery-port", "0", "--on-ground", "--duration", "600"],
        stdout=log, stderr=log)
    try:
        ports = None
        end = time.monotonic() + 30
        while ports is None and time.monotonic() < end:
            m = re.search(r"HTTP port (\d+), telemetry port (\d+), discovery port (\d+)",
                          open(log_path).read())
            if m:
                ports = [int(x) for x in m.groups()]
            else:
                threading.Event().wait(0.05)
        assert ports, "the emulator never said its ports: " + open(log_path).read()
        http, tel_port, disc = ports

        # Discovery: the 19 bytes, answered to our source port.
        u = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        u.settimeout(3)
        u.sendto(b"DISCOVER_WILDBRIDGE", ("127.0.0.1", disc))
        reply, _ = u.recvfrom(1024)
        parts = reply.decode().split(":")
        assert parts[0] == "WILDBRIDGE_HERE" and parts[1] == "127.0.0.1", reply
        name = parts[2]
        base = "http://%s:%d" % (parts[1], http)

        cfg = requests.get(base + "/config", timeout=5).json()
        assert cfg["droneName"] == name and cfg["telemetryPort"] == tel_port, cfg

        def send(path, data=""):
            r = requests.post(base + path, data=str(data), timeout=5)
            assert r.status_code == 200, r.status_code
            return r.text

        tel = Telemetry("127.0.0.1", tel_port)
        tel.start()
        until(lambda: "location" in tel.get(), 5, "telemetry")
        start_alt = tel.get()["location"]["altitude"]

        assert send("/send/takeoff") == "Takeoff command sent."
        until(lambda: tel.get()["flightMode"] == "AUTO_TAKE_OFF", 5, "AUTO_TAKE_OFF")
        until(lambda: tel.get()["flightMode"] == "GPS" and
              tel.get()["location"]["altitude"] > start_alt + 0.5, 15, "the take-off")

        assert send("/send/enableVirtualStick") == "Received: enableVirtualStick"
        until(lambda: tel.get()["flightMode"] == "VIRTUAL_STICK", 5, "VIRTUAL_STICK")

        # Throttle up at 10 Hz (the app's client clamps to 0.3), then zero.
        alt0 = tel.get()["location"]["altitude"]
        t_end = time.monotonic() + 3
        while time.monotonic() < t_end:
            text = send("/send/stick", "%.4f,%.4f,%.4f,%.4f" % (0, 0.3, 0, 0))
            assert text.startswith("Received: leftX: 0.0, leftY: 0.3"), text
            threading.Event().wait(0.1)
        assert send("/send/stick", "0,0,0,0").startswith("Received:")
        until(lambda: tel.get()["location"]["altitude"] > alt0 + 1.5, 5, "the climb")
        assert abs(tel.get()["speed"]["z"]) < 2.0

        assert send("/send/nonexistent") == "Not Found: /send/nonexistent"
        assert send("/send/stick", "x").startswith("Error processing request")
        assert send("/get/isManualOverrideActive") == "false"

        assert send("/send/land") == "Landing command sent."
        until(lambda: tel.get()["flightMode"] == "AUTO_LANDING", 5, "AUTO_LANDING")
        until(lambda: tel.get()["location"]["altitude"] < start_alt + 0.2, 30, "touch-down")
        assert tel.repeats > 0, "no repeated telemetry line"
        print("wildbridge interop: discovery, /config, take-off, virtual sticks, climb, land: ok "
              "(%d telemetry lines, %d repeats)" % (tel.lines, tel.repeats))
        tel.stop = True
        return 0
    except AssertionError as e:
        print("wildbridge interop FAILED:", e)
        return 1
    finally:
        app.terminate()
        app.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main())

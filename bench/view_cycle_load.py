#!/usr/bin/env python3
"""Controller cycle time with and without a browser on the live view, side by side.

Runs the teleoperated walk twice (`telewalk robot --sim --view 0` + the scripted `telewalk operator`,
both real time): once with nobody on the view, once with headless Chromium (software WebGL) showing
the live view, the operator page or both (--pages). In the second run the operator starts once the pages receive
frames, so the whole walk runs with the browser connected. Prints the controller cycle and QP
p50 / p99 of both runs from the robot's JSON summary.

Usage: bench/view_cycle_load.py [--telewalk build/bin/telewalk] [--duration 20]
"""
import argparse
import json
import os
import re
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "apps"))
import cdp  # noqa: E402


def port_pair():
    while True:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        p = s.getsockname()[1]
        s.close()
        if p % 2 == 1 and p < 65000:
            return p


def run(telewalk, config, duration, with_browser, pages, realtime):
    address = f"tcp://127.0.0.1:{port_pair()}"
    err = tempfile.NamedTemporaryFile("w+", suffix=".err", delete=False)
    robot = subprocess.Popen([telewalk, "robot", "--sim", "--config", config, "--address", address, "--view", "0", "--json",
                              "--idle-exit", "1.0", "--duration", str(duration + 30)] + (["--realtime"] if realtime else []),
                             stdout=subprocess.PIPE, stderr=err, text=True)
    port = None
    for _ in range(100):
        m = re.search(r"http://127\.0\.0\.1:([0-9]+)/ \(live\)", open(err.name).read())
        if m:
            port = int(m.group(1))
            break
        time.sleep(0.1)
    if port is None:
        raise RuntimeError(open(err.name).read())
    browser = op = None
    if with_browser:
        browser = cdp.Chromium(1024, 600)
        if pages in ("live", "both"):
            live = browser.open(f"http://127.0.0.1:{port}/")
            live.wait_for("window.telewalk && window.telewalk.frames > 5", 40)
        if pages in ("operator", "both"):
            op = browser.open(f"http://127.0.0.1:{port}/operator.html")
            op.wait_for("window.telewalk && window.telewalk.eyeDraws > 5", 40)
    operator = subprocess.Popen([telewalk, "operator", "--config", config, "--address", address, "--duration", str(duration)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    operator.wait()
    extra = ""
    if op:
        extra = f", eye view {op.eval('window.telewalk.fps'):.0f} frames/s"
    out, _ = robot.communicate(timeout=60)
    if browser:
        browser.close()
    s = json.loads(out)
    w = s["walk"]
    return w, extra


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--telewalk", default=os.path.join(HERE, "..", "build", "bin", "telewalk"))
    ap.add_argument("--config", default=os.path.join(HERE, "..", "config", "teleop.toml"))
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--realtime", action="store_true", help="the robot's loop with --realtime (SCHED_FIFO, pinned, mlockall)")
    ap.add_argument("--pages", choices=["live", "operator", "both"], default="live",
                    help="what the browser shows: the live view, the operator page, or both (two windows)")
    a = ap.parse_args()
    rows = []
    for with_browser in (False, True):
        w, extra = run(a.telewalk, a.config, a.duration, with_browser, a.pages, a.realtime)
        if a.realtime:
            extra += f" ({w.get('realtime_settings', 'no real-time report')})"
        c, q = w["cycle_time_us"], w["qp_solve_time_us"]
        rows.append((with_browser, w["cycles"], c, q, w["fell"], extra))
    print("live view client     cycles  cycle p50 / p99 [us]  QP p50 / p99 [us]")
    for with_browser, n, c, q, fell, extra in rows:
        print(f"{'Chromium: ' + a.pages if with_browser else 'none':<20} {n:>6}  {c['p50']:8.1f} / {c['p99']:8.1f}    "
              f"{q['p50']:7.1f} / {q['p99']:7.1f}{'  FELL' if fell else ''}{extra}")


if __name__ == "__main__":
    main()

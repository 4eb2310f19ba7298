"""End to end in headless Chromium (software WebGL), against a real teleoperated run: `telewalk robot
--sim --view 0` and the scripted `telewalk operator` as processes, the live view and the operator page
in two tabs driven over the DevTools protocol (cdp.py).

Checks: frames reach both pages; the live view draws the robot, the charts and executed footsteps;
the eye view is not blank and changes when the head turns (two screenshots taken when the streamed
neck yaw differs by more than 12 degrees); the eye view runs at >= 30 frames/s; the head-to-frame
latency is measured; clicking the e-stop button stops the robot (the stream's safety turns to
emergency stop, and the robot run's summary says e-stop from the view). Prints the figures; keeps the
screenshots in $TELEWALK_ARTIFACTS (default: the build tree's test_artifacts/operator_page).

Usage: operator_page_test.py TELEWALK_BINARY SOURCE_DIR [ARTIFACT_DIR]
"""
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402
from PIL import Image, ImageChops  # noqa: E402

T_START = time.time()
BUDGET_S = 85


def fail(msg):
    print(f"FAIL: {msg}", flush=True)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print(f"ok: {msg}", flush=True)


def free_port_pair():
    # The robot binds P (commands) and P + 1 (state): an odd P whose pair is free.
    for _ in range(50):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        p = s.getsockname()[1]
        s.close()
        if p % 2 == 1 and p < 65000:
            t = socket.socket()
            try:
                t.bind(("127.0.0.1", p + 1))
                t.close()
                return p
            except OSError:
                t.close()
    fail("no free port pair")


def image_stats(path, box):
    im = Image.open(path).convert("RGB").crop(box)
    small = im.resize((im.width // 2, im.height // 2))
    colours = len(set(small.getdata()))
    return im, colours


def main():
    binary, source = sys.argv[1], sys.argv[2]
    art = sys.argv[3] if len(sys.argv) > 3 else os.environ.get("TELEWALK_ARTIFACTS", tempfile.mkdtemp(prefix="telewalk_op_"))
    os.makedirs(art, exist_ok=True)
    work = tempfile.mkdtemp(prefix="telewalk_operator_page_")
    # The teleop config with a scripted operator who stands 10 s turning the head +-30 deg every 4 s,
    # then walks (the e-stop comes while walking).
    cfg_text = open(os.path.join(source, "config/teleop.toml")).read()
    cfg_text = cfg_text.replace('description = "../models/icub/robot.toml"',
                                f'description = "{os.path.join(source, "models/icub/robot.toml")}"')
    # The ideal plant: a quarter less simulation CPU on a 2-core machine where the page's frame rate is
    # measured (the e-stop and the view do not depend on the plant's profile).
    cfg_text, n = re.subn(r'^profile = "realistic"', 'profile = "ideal"', cfg_text, flags=re.M)
    check(n == 1, "config: the ideal plant")
    for key, value in {"stand_s": "10.0", "walk_s": "10.0", "head_turn_deg": "30.0", "head_period_s": "4.0"}.items():
        cfg_text, n = re.subn(rf"^{key} = [0-9.]+", f"{key} = {value}", cfg_text, flags=re.M)
        check(n == 1, f"config key {key} set")
    cfg = os.path.join(work, "teleop.toml")
    open(cfg, "w").write(cfg_text)
    port = free_port_pair()
    address = f"tcp://127.0.0.1:{port}"
    robot_out, robot_err = open(os.path.join(work, "robot.json"), "w"), open(os.path.join(work, "robot.err"), "w")
    robot = subprocess.Popen([binary, "robot", "--sim", "--config", cfg, "--address", address, "--view", "0", "--json",
                              "--duration", "70", "--idle-exit", "1.0"], stdout=robot_out, stderr=robot_err)
    operator = None
    browser = None
    W, H = 800, 450
    try:
        view_port = None
        for _ in range(100):
            m = re.search(r"http://127\.0\.0\.1:([0-9]+)/ \(live\)", open(robot_err.name).read())
            if m:
                view_port = int(m.group(1))
                break
            time.sleep(0.1)
        check(view_port is not None, f"robot serves the live view ({open(robot_err.name).read()[-300:]})")
        base = f"http://127.0.0.1:{view_port}"
        browser = cdp.Chromium(W, H)
        # The live view first, alone (each page is its own window: software WebGL shares two cores).
        live = browser.open(f"{base}/")
        live.wait_for("window.telewalk && window.telewalk.frames > 5 && window.telewalk.chartsDrawn > 5", 40, "live view frames")
        live_shot = live.screenshot(os.path.join(art, "live_view_standing.png"))
        _, colours_l = image_stats(live_shot, (0, 0, W, H))
        check(colours_l > 100, f"the live view is not blank ({colours_l} colours)")
        check(live.eval("window.telewalk.planned") >= 2 and live.eval("window.telewalk.executed") >= 2,
              "the live view has the planned footsteps and the executed ones so far (the start)")
        browser.close_page(live)
        op = browser.open(f"{base}/operator.html")
        op.wait_for("window.telewalk && window.telewalk.frames > 5 && window.telewalk.eyeDraws > 5", 40, "operator page frames")
        operator = subprocess.Popen([binary, "operator", "--config", cfg, "--address", address, "--duration", "22"],
                                    stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, "operator.err"), "w"))
        t_op = time.time()
        op.wait_for("window.telewalk.latency.n >= 20", 8, "head-to-frame latency samples")
        # Two eye frames with the head turned apart, while the robot stands.
        neck = lambda: op.eval("window.telewalk.neck ? window.telewalk.neck[2] : null")  # noqa: E731
        op.wait_for("window.telewalk.neck && Math.abs(window.telewalk.neck[2]) > 0.2", 4, "the head turned to one side")
        yaw_a = neck()
        shot_a = op.screenshot(os.path.join(art, "eye_a.png"))
        deadline = time.time() + 4
        yaw_b = yaw_a
        while time.time() < deadline and abs(yaw_b - yaw_a) < 0.35:  # 20 deg
            time.sleep(0.05)
            yaw_b = neck()
        shot_b = op.screenshot(os.path.join(art, "eye_b.png"))
        t_shots = time.time() - t_op
        print(f"neck yaw at the two screenshots: {math.degrees(yaw_a):.1f} deg, {math.degrees(yaw_b):.1f} deg ({t_shots:.1f} s after the operator started)")
        check(abs(yaw_b - yaw_a) >= 0.35, "the head turned by >= 20 deg between the screenshots")
        check(t_shots < 9.5, "both screenshots while the robot stands (the script walks from 10 s)")
        box = (0, 0, W - 300, H)  # left of the panel
        im_a, colours_a = image_stats(shot_a, box)
        im_b, colours_b = image_stats(shot_b, box)
        diff = ImageChops.difference(im_a, im_b).convert("L")
        changed = sum(1 for v in diff.getdata() if v > 40) / (im_a.width * im_a.height)
        print(f"eye view: {colours_a} / {colours_b} colours, {100 * changed:.1f} % of the pixels changed")
        check(colours_a > 30 and colours_b > 30, "the eye view is not blank")
        check(changed > 0.02, "the eye view changes when the head turns")
        # The page's rate over its last second, read five times: the median (one reading can catch a
        # burst of load from elsewhere on the machine).
        # The page adapts its drawing resolution to hold >= 30 frames/s (a step per 1.5 s, 0.75 each):
        # give it the steps a loaded machine needs, then read.
        op.wait_for("window.telewalk.fps >= 33 || window.telewalk.renderScale <= 0.25", 12,
                    "the eye view adapted its resolution")
        readings = []
        for _ in range(5):
            readings.append(op.eval("window.telewalk.fps"))
            time.sleep(0.6)
        fps = sorted(readings)[2]
        res = op.eval("window.telewalk.resolution")
        check(fps >= 30, f"eye view at {fps:.1f} frames/s, {res} px (median of {', '.join(f'{r:.1f}' for r in readings)}; >= 30)")
        shown = op.eval("document.getElementById('eyeres').textContent")
        check(res in shown and "frames/s" in shown, f"the page shows the eye view's resolution and rate ({shown})")
        # Walking (from 10 s): the e-stop button.
        op.wait_for("window.telewalk.walkingSeen", 8, "the robot walking (a command with speed)")
        op.wait_for("window.telewalk.executed >= 4", 10, "two steps landed (executed footsteps beyond the start)")
        op.wait_for("window.telewalk.safety === 0", 2, "robot ok before the e-stop")
        op.click("#estop")
        t_click = time.time()
        op.wait_for("window.telewalk.safety === 2", 3, "the stream's safety turns to emergency stop")
        print(f"e-stop: clicked, the robot's stream says emergency stop {1e3 * (time.time() - t_click):.0f} ms later")
        check(op.eval("window.telewalk.estop") == "accepted", "the server accepted the e-stop POST")
        lat = op.eval("window.telewalk.latency")
        fps = op.eval("window.telewalk.fps")
        op.screenshot(os.path.join(art, "operator_page_estop.png"))
        time.sleep(1.2)  # one more /report after the last samples
        print(f"head command -> eye frame drawn: p50 {lat['p50']:.1f} ms, p99 {lat['p99']:.1f} ms ({lat['n']} samples); eye view {fps:.1f} frames/s")
        browser.close_page(op)
        # The live view again, joining late: it gets every executed footstep so far.
        live = browser.open(f"{base}/")
        live.wait_for("window.telewalk && window.telewalk.frames > 3 && window.telewalk.executed >= 4", 30,
                      "executed footsteps in the live view")
        live.screenshot(os.path.join(art, "live_view_walked.png"))
        browser.close_page(live)
        operator.wait(timeout=max(1, BUDGET_S - (time.time() - T_START)))
        robot.wait(timeout=max(1, BUDGET_S - (time.time() - T_START)))
        summary = json.loads(open(robot_out.name).read())
        check(summary["emergency_stopped"] and summary["emergency_stop_source"] == "view",
              "the robot run's summary: emergency stop, from the view")
        check(not summary["walk"]["fell"], "the robot did not fall")
        page = summary["operator_page"]
        check(page["reports"] > 0 and page["head_to_frame_samples"] > 0,
              f"the summary has the page's figures: p50 {page['head_to_frame_p50_ms']:.1f} ms, p99 {page['head_to_frame_p99_ms']:.1f} ms, {page['eye_fps']:.1f} frames/s")
        print(f"screenshots in {art}; took {time.time() - T_START:.1f} s")
    finally:
        if browser:
            browser.close()
        for p in (operator, robot):
            if p and p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    p.kill()
    check(time.time() - T_START < 90, "within 90 s")


if __name__ == "__main__":
    main()

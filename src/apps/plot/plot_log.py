#!/usr/bin/python3
"""PNG figures from a `telewalk walk --log` MATLAB v5 log (called by `telewalk plot`).

usage: plot_log.py LOG.mat OUT_DIR [--limits LIMITS.json]

LIMITS.json: {"joints": [{"name": ..., "lower": rad, "upper": rad}, ...]} in the order of the
columns of joints_measured (the robot TOML's controlled joints; `telewalk plot` writes it).
Every figure has a fixed size in pixels (FIGURES below), so that a test can check the PNG header.
Prints one line per file written. Exit code 2 for a log that cannot be read or lacks a signal.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

DPI = 100
# file name -> (width px, height px)
FIGURES = {
    "hands_pose.png": (1400, 1200),
    "com_dcm_zmp.png": (1400, 900),
    "footsteps_top.png": (1000, 1000),
    "joints.png": (1600, 1300),
    "solver_time.png": (1400, 700),
    "hands_pose_F.png": (1400, 900),  # only when the log has walking_frame
}
# Sole rectangles (x_min, x_max, y_min, y_max), each in its sole frame: the robot description's [contact],
# passed in LIMITS.json "soles" by `telewalk plot`; the iCub's when absent.
SOLES = {"left": (-0.068, 0.131, -0.045, 0.053), "right": (-0.068, 0.131, -0.053, 0.045)}

REQUIRED = {
    "t": 1, "com_measured": 3, "com_desired": 3, "dcm_measured": 2, "dcm_desired": 2,
    "zmp_measured": 2, "zmp_desired": 2, "left_foot_measured": 3, "left_foot_desired": 3,
    "right_foot_measured": 3, "right_foot_desired": 3, "feet_contact": 2,
    "left_hand_measured": 6, "left_hand_desired": 6, "right_hand_measured": 6,
    "right_hand_desired": 6, "joints_measured": 1, "joints_reference": 1,
    "qp_solve_time_s": 1, "qp_iterations": 1, "qp_status": 1, "cycle_time_s": 1, "true_base": 6,
}


class LogError(Exception):
    pass


def load_log(path):
    import scipy.io
    try:
        raw = scipy.io.loadmat(path)
    except Exception as e:  # scipy raises several types for a file that is not a v5 .mat
        raise LogError(f"{path}: not a readable MATLAB v5 .mat file ({e})")
    d = {}
    for name, width in REQUIRED.items():
        if name not in raw:
            raise LogError(f"{path}: missing variable '{name}' (not a `telewalk walk --log` file?)")
        a = np.asarray(raw[name], dtype=float)
        if a.ndim != 2 or a.shape[1] < width:
            raise LogError(f"{path}: variable '{name}' has shape {a.shape}, expected N x {width}")
        d[name] = a
    n = d["t"].shape[0]
    if n < 2:
        raise LogError(f"{path}: {n} samples, need at least 2")
    for name, a in d.items():
        if a.shape[0] != n:
            raise LogError(f"{path}: variable '{name}' has {a.shape[0]} rows, 't' has {n}")
    # Optional (newer logs): the walking frame F, for the hands in F.
    if "walking_frame" in raw:
        a = np.asarray(raw["walking_frame"], dtype=float)
        if a.ndim != 2 or a.shape != (n, 6):
            raise LogError(f"{path}: variable 'walking_frame' has shape {a.shape}, expected {n} x 6")
        d["walking_frame"] = a
    d["t"] = d["t"][:, 0]
    # Time is the x axis of every figure: finite and never stepping back, else the curves are drawn
    # scrambled. A repeated time is a real log: with sensor latency the first cycles read the same sample.
    bad = np.flatnonzero(~np.isfinite(d["t"]))
    if bad.size:
        raise LogError(f"{path}: t[{bad[0] + 1}] = {d['t'][bad[0]]}: expected finite times")
    back = np.flatnonzero(np.diff(d["t"]) < 0)
    if back.size:
        k = back[0] + 1
        raise LogError(f"{path}: t[{k + 1}] = {d['t'][k]} after t[{k}] = {d['t'][k - 1]}: expected times that never decrease")
    if d["joints_measured"].shape != d["joints_reference"].shape:
        raise LogError(f"{path}: joints_measured and joints_reference differ in shape")
    return d


def feet_yaw(d, side):
    """Foot yaw per sample: the log's foot column 5 if it has x y z roll pitch yaw, else the base yaw
    (true_base column 5), an approximation that is exact when standing and walking straight."""
    a = d[f"{side}_foot_measured"]
    if a.shape[1] >= 6:
        return a[:, 5]
    return d["true_base"][:, 5]


def sole_corners(x, y, yaw, side):
    x0, x1, ylo, yhi = SOLES[side]
    local = np.array([[x0, ylo], [x1, ylo], [x1, yhi], [x0, yhi]])
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    return local @ R.T + np.array([x, y])


def support_limits(d):
    """Per sample: min/max x and y of the soles in contact (NaN when none is)."""
    n = d["t"].shape[0]
    lim = np.full((n, 4), np.nan)  # xmin xmax ymin ymax
    contact = d["feet_contact"] > 0.5
    yaws = {s: feet_yaw(d, s) for s in ("left", "right")}
    for k in range(n):
        pts = []
        for i, side in enumerate(("left", "right")):
            if contact[k, i]:
                p = d[f"{side}_foot_measured"][k]
                pts.append(sole_corners(p[0], p[1], yaws[side][k], side))
        if pts:
            P = np.vstack(pts)
            lim[k] = [P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()]
    return lim


def contact_intervals(flag):
    """(start, end) index pairs (end exclusive) of the runs where flag is true."""
    runs, start = [], None
    for k, f in enumerate(flag):
        if f and start is None:
            start = k
        elif not f and start is not None:
            runs.append((start, k))
            start = None
    if start is not None:
        runs.append((start, len(flag)))
    return runs


def new_figure(name, nrows=1, ncols=1, **kw):
    w, h = FIGURES[name]
    fig, axes = plt.subplots(nrows, ncols, figsize=(w / DPI, h / DPI), dpi=DPI, squeeze=False, **kw)
    return fig, axes


def save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)  # no bbox_inches="tight": the size stays FIGURES[name]
    plt.close(fig)
    print(path)


def plot_hands(d, out_dir):
    name = "hands_pose.png"
    fig, ax = new_figure(name, 6, 2, sharex=True)
    labels = ["x [m]", "y [m]", "z [m]", "roll [deg]", "pitch [deg]", "yaw [deg]"]
    t = d["t"]
    for c, side in enumerate(("left", "right")):
        meas, des = d[f"{side}_hand_measured"], d[f"{side}_hand_desired"]
        for r in range(6):
            scale = 1.0 if r < 3 else 180.0 / math.pi
            a = ax[r, c]
            dr, mr = des[:, r], meas[:, r]
            if r >= 3:  # angles: no jumps of 2 pi in the plot
                dr, mr = np.unwrap(dr), np.unwrap(mr)
            a.plot(t, dr * scale, "--", color="tab:red", lw=1.2, label="desired")
            a.plot(t, mr * scale, color="tab:blue", lw=1.0, label="measured")
            a.set_ylabel(labels[r])
            a.grid(alpha=0.3)
        ax[0, c].set_title(f"{side} hand pose (world frame)")
        ax[5, c].set_xlabel("time [s]")
    ax[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle("Hand pose tracking: desired vs measured (paper figure 3)")
    fig.tight_layout()
    save(fig, out_dir, name)


def rotation_zyx(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll) for each row of an (n, 3) array: (n, 3, 3)."""
    r, p, y = rpy[:, 0], rpy[:, 1], rpy[:, 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1)], -2)


def in_frame_f(pose_w, frame_w):
    """Hand poses (n, 6: position, roll pitch yaw in W) expressed in F (n, 6: position in F, and the
    hand's yaw relative to F's) from F's poses in W (n, 6)."""
    R_WF = rotation_zyx(frame_w[:, 3:6])
    p_F = np.einsum("nji,nj->ni", R_WF, pose_w[:, :3] - frame_w[:, :3])
    R_FH = np.einsum("nji,njk->nik", R_WF, rotation_zyx(pose_w[:, 3:6]))
    yaw = np.arctan2(R_FH[:, 1, 0], R_FH[:, 0, 0])
    return p_F, yaw


def plot_hands_in_f(d, out_dir):
    """The hands in the walking frame F, where the operator's targets live: a target held still is a
    flat line here even while the robot walks and turns (in W it moves with the robot)."""
    name = "hands_pose_F.png"
    if "walking_frame" not in d:
        print("plot_log.py: no walking_frame in the log (an older log): hands_pose_F.png skipped", file=sys.stderr)
        return
    fig, ax = new_figure(name, 4, 2, sharex=True)
    labels = ["x in F [m]", "y in F [m]", "z in F [m]", "yaw to F [deg]"]
    t = d["t"]
    for c, side in enumerate(("left", "right")):
        for kind, style, color in (("desired", "--", "tab:red"), ("measured", "-", "tab:blue")):
            p_F, yaw = in_frame_f(d[f"{side}_hand_{kind}"], d["walking_frame"])
            series = [p_F[:, 0], p_F[:, 1], p_F[:, 2], np.degrees(np.unwrap(yaw))]
            for r in range(4):
                ax[r, c].plot(t, series[r], style, color=color, lw=1.2 if kind == "desired" else 1.0, label=kind)
        for r in range(4):
            ax[r, c].set_ylabel(labels[r])
            ax[r, c].grid(alpha=0.3)
        ax[0, c].set_title(f"{side} hand in the walking frame F")
        ax[3, c].set_xlabel("time [s]")
    ax[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle("Hand poses in F (ground under the planned CoM, yaw following the feet): desired vs measured")
    fig.tight_layout()
    save(fig, out_dir, name)


def plot_com_dcm_zmp(d, out_dir):
    name = "com_dcm_zmp.png"
    fig, ax = new_figure(name, 2, 1, sharex=True)
    t = d["t"]
    lim = support_limits(d)
    for i, axis in enumerate(("x", "y")):
        a = ax[i, 0]
        lo, hi = lim[:, 2 * i], lim[:, 2 * i + 1]
        a.fill_between(t, lo, hi, color="0.85", step="mid", label="support polygon")
        a.plot(t, lo, color="0.5", lw=0.6)
        a.plot(t, hi, color="0.5", lw=0.6)
        a.plot(t, d["com_desired"][:, i], "--", color="tab:blue", lw=1.0, label="CoM desired")
        a.plot(t, d["com_measured"][:, i], color="tab:blue", lw=1.2, label="CoM measured")
        a.plot(t, d["dcm_desired"][:, i], "--", color="tab:orange", lw=1.0, label="DCM desired")
        a.plot(t, d["dcm_measured"][:, i], color="tab:orange", lw=1.2, label="DCM measured")
        a.plot(t, d["zmp_desired"][:, i], "--", color="tab:green", lw=1.0, label="ZMP desired")
        a.plot(t, d["zmp_measured"][:, i], color="tab:green", lw=0.8, alpha=0.8, label="ZMP measured")
        a.set_ylabel(f"{axis} [m]")
        a.grid(alpha=0.3)
    ax[0, 0].legend(loc="upper left", fontsize=8, ncol=4)
    ax[1, 0].set_xlabel("time [s]")
    fig.suptitle("CoM, DCM and ZMP with the support polygon limits (soles in contact; foot yaw from the log)")
    fig.tight_layout()
    save(fig, out_dir, name)


def plot_footsteps(d, out_dir):
    name = "footsteps_top.png"
    fig, ax = new_figure(name)
    a = ax[0, 0]
    contact = d["feet_contact"] > 0.5
    colors = {"left": "tab:blue", "right": "tab:red"}
    for i, side in enumerate(("left", "right")):
        p = d[f"{side}_foot_measured"]
        yaw = feet_yaw(d, side)
        for n_step, (s, e) in enumerate(contact_intervals(contact[:, i])):
            k = (s + e - 1) // 2
            c = sole_corners(p[k, 0], p[k, 1], yaw[k], side)
            a.fill(c[:, 0], c[:, 1], facecolor=colors[side], alpha=0.15, edgecolor=colors[side],
                   lw=1.0, label=f"{side} footsteps" if n_step == 0 else None)
        a.plot(d[f"{side}_foot_desired"][:, 0], d[f"{side}_foot_desired"][:, 1], ":", color=colors[side],
               lw=0.8, label=f"{side} foot desired")
    a.plot(d["com_desired"][:, 0], d["com_desired"][:, 1], "--", color="k", lw=1.0, label="CoM desired")
    a.plot(d["com_measured"][:, 0], d["com_measured"][:, 1], color="k", lw=1.4, label="CoM measured")
    a.plot(d["zmp_measured"][:, 0], d["zmp_measured"][:, 1], color="tab:green", lw=0.5, alpha=0.5, label="ZMP measured")
    a.set_aspect("equal", adjustable="datalim")
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.grid(alpha=0.3)
    a.legend(loc="best", fontsize=8)
    a.set_title("Footsteps and CoM path, seen from above")
    fig.tight_layout()
    save(fig, out_dir, name)


def plot_joints(d, limits, out_dir):
    name = "joints.png"
    q, qr = d["joints_measured"], d["joints_reference"]
    n = q.shape[1]
    ncols = 5
    nrows = max(1, math.ceil(n / ncols))
    fig, ax = new_figure(name, nrows, ncols, sharex=True)
    t = d["t"]
    deg = 180.0 / math.pi
    for j in range(nrows * ncols):
        a = ax[j // ncols, j % ncols]
        if j >= n:
            a.axis("off")
            continue
        # Measured underneath and wider, the reference dashed on top: where they agree both stay visible.
        a.plot(t, q[:, j] * deg, color="tab:blue", lw=1.6, alpha=0.7, zorder=2, label="measured")
        a.plot(t, qr[:, j] * deg, "--", color="tab:red", lw=0.9, zorder=3, label="reference")
        title = f"joint {j}"
        if limits and j < len(limits):
            lo, hi = limits[j]["lower"] * deg, limits[j]["upper"] * deg
            a.axhline(lo, color="k", lw=1.0)
            a.axhline(hi, color="k", lw=1.0)
            span = hi - lo
            a.set_ylim(lo - 0.08 * span, hi + 0.08 * span)
            title = limits[j]["name"]
        a.set_title(title, fontsize=9)
        a.tick_params(labelsize=7, labelbottom=True)
        a.grid(alpha=0.3)
        if j + ncols >= n:  # the lowest plot of its column
            a.set_xlabel("time [s]", fontsize=8)
    fig.suptitle("Joint positions [deg]")
    handles = [plt.Line2D([], [], color="tab:blue", lw=1.6, alpha=0.7), plt.Line2D([], [], color="tab:red", ls="--", lw=0.9),
               plt.Line2D([], [], color="k", lw=1.0)]
    fig.legend(handles, ["measured", "reference", "joint limits"], loc="upper right", ncol=3, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    save(fig, out_dir, name)


def plot_solver(d, out_dir):
    name = "solver_time.png"
    fig, ax = new_figure(name, 2, 1, sharex=True)
    t = d["t"]
    a = ax[0, 0]
    a.plot(t, d["qp_solve_time_s"][:, 0] * 1e3, color="tab:blue", lw=0.8, label="QP solve")
    a.plot(t, d["cycle_time_s"][:, 0] * 1e3, color="tab:orange", lw=0.8, alpha=0.8, label="controller cycle")
    failed = d["qp_status"][:, 0] != 0
    if failed.any():
        a.plot(t[failed], d["qp_solve_time_s"][failed, 0] * 1e3, "x", color="tab:red", label="QP not solved")
    period_ms = float(np.median(np.diff(t))) * 1e3 if len(t) > 1 else float("nan")
    if np.isfinite(period_ms):
        a.axhline(period_ms, color="k", lw=1.0, ls="--", label=f"control period ({period_ms:.0f} ms)")
    a.set_yscale("log")
    # Labels at 1, 2 and 5 of every decade (one label per decade said too little on a narrow range).
    a.yaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    a.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    a.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    a.set_ylabel("time per cycle [ms]")
    a.grid(alpha=0.3, which="both")
    a.legend(loc="upper right", fontsize=8)
    p50, p99 = np.nanpercentile(d["qp_solve_time_s"][:, 0] * 1e3, [50, 99])
    a.set_title(f"Whole-body QP solve time per cycle (p50 {p50:.3f} ms, p99 {p99:.3f} ms, "
                f"{int(failed.sum())} not solved of {len(t)})")
    b = ax[1, 0]
    b.step(t, d["qp_iterations"][:, 0], where="mid", color="tab:purple", lw=0.8)
    b.set_ylabel("QP iterations")
    b.set_xlabel("time [s]")
    b.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, out_dir, name)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("out_dir")
    ap.add_argument("--limits", help="joint limits JSON")
    args = ap.parse_args(argv)
    try:
        d = load_log(args.log)
    except LogError as e:
        print(f"plot_log.py: {e}", file=sys.stderr)
        return 2
    limits = None
    if args.limits:
        with open(args.limits) as f:
            spec = json.load(f)
        limits = spec["joints"]
        for side in ("left", "right"):
            if side in spec.get("soles", {}):
                SOLES[side] = tuple(spec["soles"][side])
        if len(limits) != d["joints_measured"].shape[1]:
            print(f"plot_log.py: {len(limits)} joint limits for {d['joints_measured'].shape[1]} logged joints",
                  file=sys.stderr)
            return 2
    os.makedirs(args.out_dir, exist_ok=True)
    plot_hands(d, args.out_dir)
    plot_hands_in_f(d, args.out_dir)
    plot_com_dcm_zmp(d, args.out_dir)
    plot_footsteps(d, args.out_dir)
    plot_joints(d, limits, args.out_dir)
    plot_solver(d, args.out_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

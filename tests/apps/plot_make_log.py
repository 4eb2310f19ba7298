#!/usr/bin/python3
"""Writes a small synthetic log with every signal of `telewalk walk --log` (scipy.io.savemat, MATLAB v5),
for the plot tests. usage: plot_make_log.py OUT.mat [--drop NAME | --nan-time | --time-back | --short NAME | --narrow NAME]
(a log spoilt one way, for the refusal tests)"""
import os
import sys

import numpy as np
import scipy.io

out = sys.argv[1]
drop = sys.argv[3] if len(sys.argv) > 3 and sys.argv[2] == "--drop" else None
spoil = sys.argv[2] if len(sys.argv) > 2 and sys.argv[2] != "--drop" else None
n, nj = 300, 26
t = np.arange(n) * 0.01
step = (np.arange(n) // 60) % 2  # alternate single supports every 0.6 s
x = 0.1 * t
lf = np.c_[x + 0.05 * step, np.full(n, 0.073), 0.02 * step]
rf = np.c_[x + 0.05 * (1 - step), np.full(n, -0.073), 0.02 * (1 - step)]
com = np.c_[x, 0.03 * np.sin(2 * np.pi * t / 1.2), np.full(n, 0.5)]
hand = np.c_[0.2 + 0.01 * t, 0.15 + 0.02 * np.sin(t), 0.45 + 0.01 * np.cos(t), 0.1 * np.sin(t), -0.5 + 0 * t, 3.1 + 0.1 * t]
q = 0.1 * np.sin(np.outer(t, np.arange(1, nj + 1) * 0.3))
d = {
    "t": t[:, None], "com_measured": com, "com_desired": com + 0.001,
    "dcm_measured": com[:, :2] + 0.01, "dcm_desired": com[:, :2] + 0.012,
    "zmp_measured": com[:, :2] - 0.01, "zmp_desired": com[:, :2] - 0.012,
    "left_foot_measured": lf, "left_foot_desired": lf, "right_foot_measured": rf, "right_foot_desired": rf,
    "feet_contact": np.c_[1 - (lf[:, 2] > 0.01), 1 - (rf[:, 2] > 0.01)].astype(float),
    "left_hand_measured": hand, "left_hand_desired": hand + 0.005,
    "right_hand_measured": hand * [1, -1, 1, 1, 1, 1], "right_hand_desired": hand * [1, -1, 1, 1, 1, 1] + 0.005,
    "joints_measured": q, "joints_reference": q + 0.001,
    "qp_solve_time_s": 5e-5 + 1e-5 * np.abs(np.sin(t))[:, None], "qp_iterations": np.full((n, 1), 3.0),
    "qp_status": np.zeros((n, 1)), "cycle_time_s": np.full((n, 1), 8e-5),
    "walking_frame": np.c_[com[:, 0], com[:, 1], np.zeros(n), np.zeros(n), np.zeros(n), 0.3 * t],
    "true_base": np.c_[com[:, 0], com[:, 1], np.full(n, 0.58), np.zeros(n), np.full(n, -0.24), np.zeros(n)],
}
# The robot that "ran" (meta_robot_toml: view --replay and plot draw it); no hashes, as in an older log.
d["meta_robot"] = "icub-2.5-telewalk"
d["meta_robot_toml"] = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "models",
                                                     "icub", "robot.toml"))
if drop:
    del d[drop]
if spoil == "--nan-time":
    d["t"][100, 0] = np.nan
elif spoil == "--time-back":
    d["t"][100, 0] = d["t"][98, 0]
elif spoil == "--short":
    d[sys.argv[3]] = d[sys.argv[3]][:-1]
elif spoil == "--narrow":
    d[sys.argv[3]] = d[sys.argv[3]][:, :3]
scipy.io.savemat(out, d)

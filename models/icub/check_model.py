#!/usr/bin/python3
"""Sanity checks of telewalk's iCub-like model (standard library only).

Reads robot.toml and the URDF it names, computes forward kinematics in the home posture with both
soles flat on the ground (the left sole defines the ground), and prints mass, CoM, support, pelvis
tilt and hand positions. It also generates the "realistic" URDF variant (root x backward, extra
fixed frames, mass on fixed chains) and checks that it describes the same physical robot, and runs
check_urdf (liburdfdom-tools) on both files when it is installed.

Usage: check_model.py [--toml models/icub/robot.toml] [--urdf OTHER.urdf] [--no-compare]
Exit code 0 if every check passes, 1 otherwise.
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))

# ---------------------------------------------------------------------------------------------
# math


def mm(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mv(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rpy_mat(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def axis_angle(axis, t):
    n = math.sqrt(sum(a * a for a in axis))
    x, y, z = (a / n for a in axis)
    c, s, C = math.cos(t), math.sin(t), 1.0 - math.cos(t)
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def mat_rpy(r):
    p = math.asin(max(-1.0, min(1.0, -r[2][0])))
    return (math.atan2(r[2][1], r[2][2]), p, math.atan2(r[1][0], r[0][0]))


class Tf:
    def __init__(self, R=None, t=None):
        self.R = R or [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]
        self.t = list(t) if t else [0.0, 0.0, 0.0]

    def __mul__(self, o):
        return Tf(mm(self.R, o.R), [a + b for a, b in zip(mv(self.R, o.t), self.t)])

    def inv(self):
        rt = tr(self.R)
        return Tf(rt, [-x for x in mv(rt, self.t)])

    def apply(self, p):
        return [a + b for a, b in zip(mv(self.R, p), self.t)]


def sym_eig3(a):
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    q = (a[0][0] + a[1][1] + a[2][2]) / 3.0
    if p1 < 1e-30:
        return sorted([a[0][0], a[1][1], a[2][2]])
    p = math.sqrt((sum((a[i][i] - q) ** 2 for i in range(3)) + 2.0 * p1) / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    det = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
           + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))
    phi = math.acos(max(-1.0, min(1.0, det / 2.0))) / 3.0
    e1 = q + 2.0 * p * math.cos(phi)
    e3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return sorted([e1, 3.0 * q - e1 - e3, e3])


# ---------------------------------------------------------------------------------------------
# URDF


def parse_origin(el):
    o = el.find("origin") if el is not None else None
    if o is None:
        return Tf()
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    return Tf(rpy_mat(*rpy), xyz)


class Urdf:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.links = {}
        for l in root.findall("link"):
            inertial = l.find("inertial")
            if inertial is not None:
                m = float(inertial.find("mass").get("value"))
                i = inertial.find("inertia")
                g = {k: float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
                I = [[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                     [g["ixz"], g["iyz"], g["izz"]]]
                self.links[l.get("name")] = (m, parse_origin(inertial), I)
            else:
                self.links[l.get("name")] = None
        self.joints = {}
        self.children = {}
        for j in root.findall("joint"):
            ax = j.find("axis")
            lim = j.find("limit")
            rec = {
                "name": j.get("name"), "type": j.get("type"),
                "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
                "origin": parse_origin(j),
                "axis": [float(v) for v in ax.get("xyz").split()] if ax is not None else [1, 0, 0],
                "lower": float(lim.get("lower", "0")) if lim is not None else None,
                "upper": float(lim.get("upper", "0")) if lim is not None else None,
            }
            self.joints[rec["name"]] = rec
            self.children.setdefault(rec["parent"], []).append(rec)
        childs = {j["child"] for j in self.joints.values()}
        roots = [n for n in self.links if n not in childs]
        assert len(roots) == 1, roots
        self.root = roots[0]

    def revolute(self):
        return [j for j in self.joints.values() if j["type"] in ("revolute", "continuous")]

    def fk(self, q, base=None):
        poses = {self.root: base or Tf()}
        stack = [self.root]
        while stack:
            p = stack.pop()
            for j in self.children.get(p, []):
                T = poses[p] * j["origin"]
                if j["type"] in ("revolute", "continuous"):
                    T = T * Tf(axis_angle(j["axis"], q.get(j["name"], 0.0)))
                elif j["type"] == "prismatic":
                    d = q.get(j["name"], 0.0)
                    T = T * Tf(None, [a * d for a in j["axis"]])
                poses[j["child"]] = T
                stack.append(j["child"])
        return poses

    def inertia_about_com(self, poses, c):
        """Whole-body 3x3 inertia about the CoM c, in world axes (composite rigid body)."""
        tot = [[0.0] * 3 for _ in range(3)]
        for n, rec in self.links.items():
            if rec is None:
                continue
            m, o, I = rec
            T = poses[n] * o
            Iw = mm(T.R, mm(I, tr(T.R)))
            d = [a - b for a, b in zip(T.t, c)]
            dd = sum(x * x for x in d)
            for i in range(3):
                for j in range(3):
                    tot[i][j] += Iw[i][j] + m * ((dd if i == j else 0.0) - d[i] * d[j])
        return tot

    def com(self, poses):
        mt, c = 0.0, [0.0, 0.0, 0.0]
        for n, rec in self.links.items():
            if rec is None:
                continue
            m, o, _ = rec
            p = (poses[n] * o).t
            mt += m
            c = [a + m * b for a, b in zip(c, p)]
        return mt, [x / mt for x in c]


# ---------------------------------------------------------------------------------------------


def analyse(urdf_path, cfg):
    u = Urdf(urdf_path)
    fr = cfg["frames"]
    problems = []
    nrev = len(u.revolute())
    # inertias
    for n, rec in u.links.items():
        if rec is None:
            continue
        m, o, I = rec
        e = sym_eig3(I)
        if m <= 0 or e[0] <= 0 or e[0] + e[1] < e[2] * (1 - 1e-9):
            problems.append("link %s: bad mass/inertia (m %g, principal %s)" % (n, m, e))
    # posture
    q = {}
    for n, v in cfg["joints"].get("locked_deg", {}).items():
        q[n] = math.radians(v)
    for n in cfg["joints"]["controlled"]:
        if n not in u.joints:
            problems.append("controlled joint %s not in URDF" % n)
        q[n] = math.radians(cfg["home_posture_deg"][n])
    for j in u.revolute():
        v = q.get(j["name"], 0.0)
        if j["lower"] is not None and not (j["lower"] - 1e-12 <= v <= j["upper"] + 1e-12):
            problems.append("home %s = %.2f deg outside [%.2f, %.2f]" % (
                j["name"], math.degrees(v), math.degrees(j["lower"]), math.degrees(j["upper"])))
    for k, n in fr.items():
        if n not in u.links:
            problems.append("frame %s = %s not in URDF" % (k, n))

    # zero posture geometry (straight legs)
    z = u.fk({})
    zb = z[fr["base"]]
    rel0 = lambda n: (zb.inv() * z[n]).t
    # top of the visual primitives with straight legs (robot height above the soles)
    top = -1e9
    for l in ET.parse(urdf_path).getroot().findall("link"):
        for v in l.findall("visual"):
            g = v.find("geometry")[0]
            T = zb.inv() * z[l.get("name")] * parse_origin(v)
            if g.tag == "sphere":
                h = float(g.get("radius"))
            elif g.tag == "box":
                sx = [float(x) for x in g.get("size").split()]
                h = sum(abs(T.R[2][k]) * sx[k] / 2 for k in range(3))
            elif g.tag == "cylinder":
                r, L = float(g.get("radius")), float(g.get("length"))
                h = abs(T.R[2][2]) * L / 2 + r * math.sqrt(max(0.0, 1 - T.R[2][2] ** 2))
            else:
                continue
            top = max(top, T.t[2] + h)
    zero = {
        "visual_top_above_pelvis": top,
        "sole_below_pelvis": -0.5 * (rel0(fr["left_sole"])[2] + rel0(fr["right_sole"])[2]),
        "sole_distance": math.dist(z[fr["left_sole"]].t, z[fr["right_sole"]].t),
        "head_above_pelvis": rel0(fr["head"])[2],
        "shoulder_width": math.dist(z["l_upper_arm"].t, z["r_upper_arm"].t) if "l_upper_arm" in z else float("nan"),
        "height": None,
    }
    mt0, c0 = u.com(z)

    # home posture, left sole flat on the ground at the origin
    h = u.fk(q)
    Tl = h[fr["left_sole"]]
    world = Tl.inv()  # world = left-sole frame of the home posture
    P = {n: world * T for n, T in h.items()}
    mt, c = u.com(P)
    pl, pr = P[fr["left_sole"]].t, P[fr["right_sole"]].t
    mid = [(a + b) / 2 for a, b in zip(pl, pr)]
    Rr = P[fr["right_sole"]].R
    root_z = [P[fr["base"]].R[i][2] for i in range(3)]
    chest = P[fr["torso"]]
    chest_z = [chest.R[i][2] for i in range(3)]
    ch = chest.inv()
    zmax = max(T.t[2] for T in P.values())
    res = {
        "links": len(u.links), "joints": len(u.joints), "revolute": nrev,
        "mass": mt, "mass_zero": mt0,
        "com_height": c[2],
        "inertia_com": u.inertia_about_com(P, c),
        "com_x": c[0] - mid[0], "com_y": c[1] - mid[1],
        "sole_distance": math.dist(pl, pr),
        "sole_dy": pr[1] - pl[1], "sole_dx": pr[0] - pl[0], "sole_dz": pr[2] - pl[2],
        "right_sole_rpy_deg": [math.degrees(a) for a in mat_rpy(Rr)],
        "pelvis_pitch_deg": math.degrees(math.atan2(root_z[0], root_z[2])),
        "pelvis_roll_deg": math.degrees(math.atan2(-root_z[1], root_z[2])),
        "pelvis_tilt_deg": math.degrees(math.acos(max(-1, min(1, root_z[2])))),
        "pelvis_height": P[fr["base"]].t[2],
        "chest_pitch_deg": math.degrees(math.atan2(chest_z[0], chest_z[2])),
        "l_hand_in_chest": ch.apply(P[fr["left_hand"]].t),
        "r_hand_in_chest": ch.apply(P[fr["right_hand"]].t),
        "head_height": P[fr["head"]].t[2],
        "top_frame_height": zmax,
        "frames_in_left_sole": {k: P[n] for k, n in fr.items() if k != "base"},
        "zero": zero,
        "problems": problems,
    }
    return res


def v3(v):
    return "(%+.4f, %+.4f, %+.4f)" % tuple(v)


def report(name, r):
    z = r["zero"]
    print("== %s" % name)
    print("  links %d, joints %d (%d revolute)" % (r["links"], r["joints"], r["revolute"]))
    print("  total mass                     %.4f kg" % r["mass"])
    print("  zero posture: soles %.4f m below the pelvis, %.4f m apart; head frame %.4f m above "
          "the pelvis" % (z["sole_below_pelvis"], z["sole_distance"], z["head_above_pelvis"]))
    if z["visual_top_above_pelvis"] > -1e8:
        print("  zero posture: top of the visual primitives %.4f m above the soles (robot height)"
              % (z["visual_top_above_pelvis"] + z["sole_below_pelvis"]))
    print("  home posture, soles flat (world = left sole frame):")
    print("    CoM height above the soles   %.4f m" % r["com_height"])
    print("    CoM - sole midpoint  x %+.4f m, y %+.4f m" % (r["com_x"], r["com_y"]))
    print("    sole distance                %.4f m (dx %+.4f, dy %+.4f, dz %+.5f)" % (
        r["sole_distance"], r["sole_dx"], r["sole_dy"], r["sole_dz"]))
    print("    right sole rpy vs left       (%+.3f, %+.3f, %+.3f) deg" % tuple(r["right_sole_rpy_deg"]))
    print("    pelvis tilt %.2f deg: pitch %+.2f deg (z axis toward +x = forward), roll %+.2f deg; "
          "pelvis height %.4f m" % (r["pelvis_tilt_deg"], r["pelvis_pitch_deg"], r["pelvis_roll_deg"],
                                     r["pelvis_height"]))
    print("    chest pitch                  %+.2f deg (z axis toward +x = forward)" % r["chest_pitch_deg"])
    print("    l_hand in chest frame        %s m" % v3(r["l_hand_in_chest"]))
    print("    r_hand in chest frame        %s m" % v3(r["r_hand_in_chest"]))
    print("    head frame height            %.4f m" % r["head_height"])
    Ic = r["inertia_com"]
    print("    whole-body inertia about CoM diag (%.5f, %.5f, %.5f) kg m^2" % (Ic[0][0], Ic[1][1], Ic[2][2]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--toml", default=os.path.join(HERE, "robot.toml"))
    ap.add_argument("--urdf", default=None, help="compare this URDF with the TOML's URDF")
    ap.add_argument("--no-compare", action="store_true")
    args = ap.parse_args()
    with open(args.toml, "rb") as f:
        cfg = tomllib.load(f)
    base_path = os.path.join(os.path.dirname(os.path.abspath(args.toml)), cfg["robot"]["urdf"])
    ok = True
    base = analyse(base_path, cfg)
    report(base_path, base)
    checks = [
        ("mass 33.06 +- 0.01", abs(base["mass"] - 33.06) < 0.01),
        ("revolute joints == 32", base["revolute"] == 32),
        ("CoM height 0.50..0.56", 0.50 <= base["com_height"] <= 0.56),
        ("|CoM x| <= 0.02", abs(base["com_x"]) <= 0.02),
        ("|CoM y| <= 0.005", abs(base["com_y"]) <= 0.005),
        ("sole distance 0.14..0.16", 0.14 <= base["sole_distance"] <= 0.16),
        ("zero-posture soles 0.619 below pelvis", abs(base["zero"]["sole_below_pelvis"] - 0.619) < 1e-9),
        ("zero-posture sole distance 0.140", abs(base["zero"]["sole_distance"] - 0.140) < 1e-9),
        ("head 0.25..0.37 above pelvis", 0.25 <= base["zero"]["head_above_pelvis"] <= 0.37),
        ("soles nearly parallel (< 0.5 deg)", max(abs(a) for a in base["right_sole_rpy_deg"]) < 0.5),
    ]
    others = []
    tmpdir = None
    if args.urdf:
        others.append(args.urdf)
    elif not args.no_compare:
        tmpdir = tempfile.mkdtemp(prefix="icub_check_")
        rp = os.path.join(tmpdir, "icub_realistic.urdf")
        subprocess.run([sys.executable, os.path.join(HERE, "generate_icub_urdf.py"), "--variant",
                        "realistic", "--out", rp], check=True)
        others.append(rp)
    for path in others:
        o = analyse(path, cfg)
        report(path, o)
        tol = 1e-9
        for key in ("mass", "com_height", "com_x", "com_y", "sole_distance", "pelvis_tilt_deg",
                    "head_height"):
            checks.append(("%s same as base (|diff| %.2e)" % (key, abs(o[key] - base[key])),
                           abs(o[key] - base[key]) < tol))
        # random postures: CoM, whole-body inertia and named frames, all seen from the left sole
        import random
        rng = random.Random(7)
        ub, uo = Urdf(base_path), Urdf(path)
        worst_r = 0.0
        for _ in range(20):
            q = {j["name"]: rng.uniform(j["lower"], j["upper"]) for j in ub.revolute()}
            vals = []
            for uu in (ub, uo):
                h = uu.fk(q)
                w = h[cfg["frames"]["left_sole"]].inv()
                P = {n: w * T for n, T in h.items()}
                mt_, c_ = uu.com(P)
                I_ = uu.inertia_about_com(P, c_)
                fl = [x for k, n in cfg["frames"].items() if k != "base"
                      for x in P[n].t + [P[n].R[i][j] for i in range(3) for j in range(3)]]
                vals.append([mt_] + c_ + [x for row in I_ for x in row] + fl)
            worst_r = max(worst_r, max(abs(a - b) for a, b in zip(*vals)))
        checks.append(("20 random postures: mass, CoM, inertia, frames same as base (max diff %.2e)"
                       % worst_r, worst_r < 1e-9))
        di = max(abs(o["inertia_com"][i][j] - base["inertia_com"][i][j]) for i in range(3) for j in range(3))
        checks.append(("whole-body inertia about CoM same as base (max diff %.2e)" % di, di < 1e-9))
        worst = 0.0
        for k, T in base["frames_in_left_sole"].items():
            T2 = o["frames_in_left_sole"][k]
            worst = max(worst, math.dist(T.t, T2.t),
                        max(abs(T.R[i][j] - T2.R[i][j]) for i in range(3) for j in range(3)))
        checks.append(("frame poses same as base (max diff %.2e)" % worst, worst < tol))
        for p in o["problems"]:
            checks.append((p, False))
    for p in base["problems"]:
        checks.append((p, False))
    if shutil.which("check_urdf"):
        for path in [base_path] + others:
            r = subprocess.run(["check_urdf", path], capture_output=True, text=True)
            checks.append(("check_urdf %s" % os.path.basename(path),
                           r.returncode == 0 and "Successfully Parsed" in r.stdout))
    else:
        print("  (check_urdf not installed: apt-get install -y liburdfdom-tools)")
    print("== checks")
    for name, good in checks:
        print("  [%s] %s" % ("ok" if good else "FAIL", name))
        ok = ok and good
    if tmpdir:
        shutil.rmtree(tmpdir)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

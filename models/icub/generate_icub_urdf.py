#!/usr/bin/python3
"""Generate telewalk's iCub-2.5-like humanoid URDF (standard library only).

Usage:
  generate_icub_urdf.py                                   -> writes models/icub/icub.urdf
  generate_icub_urdf.py --out PATH                        -> base model to PATH
  generate_icub_urdf.py --variant realistic --out PATH    -> same physical robot, described like a
                                                             real robot's URDF (root x backward /
                                                             y right, ~150 extra fixed links, mass
                                                             split over fixed chains, mesh-only
                                                             geometry, links without <inertial>)

Conventions of the base model: every link frame is parallel to root_link at the zero posture;
root_link x forward, y left, z up. Joint axis signs (left side; right side mirrored):
  pitch joints (torso, hip, knee, ankle, shoulder, elbow, wrist, neck) share the axis on both sides;
  roll and yaw axes of the right side are the negated left axes, so equal angles on both sides give a
  left/right symmetric posture.
"""
import argparse
import math
import os
import sys

# ----------------------------------------------------------------------------------------------
# Small 3-D math (row-major nested lists)


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def eye3():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def rpy_to_mat(rpy):
    # URDF: fixed-axis roll about x, then pitch about y, then yaw about z: R = Rz Ry Rx
    return mat_mul(rot_z(rpy[2]), mat_mul(rot_y(rpy[1]), rot_x(rpy[0])))


def mat_to_rpy(r):
    sp = -r[2][0]
    sp = max(-1.0, min(1.0, sp))
    p = math.asin(sp)
    if abs(sp) < 1.0 - 1e-12:
        roll = math.atan2(r[2][1], r[2][2])
        yaw = math.atan2(r[1][0], r[0][0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-r[0][1], r[1][1])
    return [roll, p, yaw]


class Tf:
    """Rigid transform: p_parent = R p_child + t."""

    def __init__(self, R=None, t=None):
        self.R = R if R is not None else eye3()
        self.t = list(t) if t is not None else [0.0, 0.0, 0.0]

    @staticmethod
    def xyz_rpy(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
        return Tf(rpy_to_mat(rpy), xyz)

    def __mul__(self, o):
        return Tf(mat_mul(self.R, o.R), [a + b for a, b in zip(mat_vec(self.R, o.t), self.t)])

    def inv(self):
        rt = transpose(self.R)
        return Tf(rt, [-x for x in mat_vec(rt, self.t)])

    def apply(self, p):
        return [a + b for a, b in zip(mat_vec(self.R, p), self.t)]


# ----------------------------------------------------------------------------------------------
# Inertia helpers


def box_inertia(m, x, y, z):
    return [[m * (y * y + z * z) / 12.0, 0.0, 0.0],
            [0.0, m * (x * x + z * z) / 12.0, 0.0],
            [0.0, 0.0, m * (x * x + y * y) / 12.0]]


def cyl_inertia(m, r, length, axis="z"):
    a = m * r * r / 2.0
    b = m * (3.0 * r * r + length * length) / 12.0
    d = {"x": (a, b, b), "y": (b, a, b), "z": (b, b, a)}[axis]
    return [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]


def sphere_inertia(m, r):
    a = 0.4 * m * r * r
    return [[a, 0.0, 0.0], [0.0, a, 0.0], [0.0, 0.0, a]]


def sym_eig3(a):
    """Eigenvalues of a symmetric 3x3 matrix (closed form)."""
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    q = (a[0][0] + a[1][1] + a[2][2]) / 3.0
    if p1 < 1e-30:
        return sorted([a[0][0], a[1][1], a[2][2]])
    p2 = sum((a[i][i] - q) ** 2 for i in range(3)) + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    detb = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
            - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
            + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))
    r = max(-1.0, min(1.0, detb / 2.0))
    phi = math.acos(r) / 3.0
    e1 = q + 2.0 * p * math.cos(phi)
    e3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    e2 = 3.0 * q - e1 - e3
    return sorted([e1, e2, e3])


def check_inertia(name, inertia):
    e = sym_eig3(inertia)
    if e[0] <= 0.0:
        raise ValueError("%s: inertia not positive definite: %s" % (name, e))
    if e[0] + e[1] < e[2] * (1.0 - 1e-9):
        raise ValueError("%s: inertia violates the triangle inequality: %s" % (name, e))


def steiner(m, d):
    """m (|d|^2 E - d d^T): inertia of a point mass m at offset d."""
    dd = sum(x * x for x in d)
    return [[m * ((dd if i == j else 0.0) - d[i] * d[j]) for j in range(3)] for i in range(3)]


def mat_add(a, b, s=1.0):
    return [[a[i][j] + s * b[i][j] for j in range(3)] for i in range(3)]


# ----------------------------------------------------------------------------------------------
# Model representation


class Inertial:
    def __init__(self, mass, origin, inertia):
        self.mass = mass
        self.origin = origin  # Tf of the inertial frame in the link frame
        self.inertia = inertia  # 3x3 about the COM, in the inertial frame


class Link:
    def __init__(self, name, inertial=None):
        self.name = name
        self.inertial = inertial
        self.visuals = []  # (Tf, geometry tuple)
        self.collisions = []


class Joint:
    def __init__(self, name, jtype, parent, child, origin, axis=None, limit=None):
        self.name = name
        self.type = jtype
        self.parent = parent
        self.child = child
        self.origin = origin
        self.axis = axis
        self.limit = limit  # (lower, upper, effort, velocity); lower/upper in rad


class Model:
    def __init__(self, name):
        self.name = name
        self.links = []
        self.joints = []
        self.link_by_name = {}
        self.comments = {}

    def add_link(self, link):
        if link.name in self.link_by_name:
            raise ValueError("duplicate link " + link.name)
        self.links.append(link)
        self.link_by_name[link.name] = link
        return link

    def add_joint(self, joint):
        self.joints.append(joint)
        return joint

    def parent_joint(self, link_name):
        for j in self.joints:
            if j.child == link_name:
                return j
        return None

    def child_joints(self, link_name):
        return [j for j in self.joints if j.parent == link_name]

    def total_mass(self):
        return sum(l.inertial.mass for l in self.links if l.inertial is not None)


D = math.radians

# ----------------------------------------------------------------------------------------------
# Facts (FACTS.md section 3) and the project's choices

HIP_Y = 0.070            # hips +-0.07 -> feet 0.140 apart with straight legs
HIP_Z = -0.1195          # 0.619 - (0.2345 + 0.2005 + 0.0645)
THIGH = 0.2345
SHANK = 0.2005
ANKLE_TO_SOLE = 0.0645
SOLE_X = (-0.068, 0.131)
SOLE_Y_LEFT = (-0.045, 0.053)
SOLE_THICKNESS = 0.02
SHOULDER_Y = 0.120       # shoulders 0.24 m apart
SHOULDER_Z = 0.175       # above the pelvis (root_link origin)
TORSO_YAW_Z = 0.032
UPPER_ARM = 0.155
FOREARM = 0.140
NECK_Z = 0.225           # neck pitch axis above the pelvis
NECK_YAW_DZ = 0.030
HEAD_FRAME = (0.080, 0.0, 0.090)   # camera-ish point, relative to the neck yaw axis

MASS = {
    "root_link": 5.09, "torso_1": 0.67, "torso_2": 0.43, "upper_torso": 7.64,
    "neck_1": 0.17, "neck_2": 0.15, "head_link": 1.51,
    # per arm: 0.45 + 0.45 + 0.75 + 0.07 + 0.64 + 0.03 + 0.25 = 2.64
    "shoulder_1": 0.45, "shoulder_2": 0.45, "upper_arm": 0.75, "elbow_1": 0.07,
    "forearm": 0.64, "wrist_1": 0.03, "hand_link": 0.25,
    # per leg: hip 0.75 + 0.71 = 1.46; thigh 1.80; shank 1.47; foot 0.40 + 0.20 + 0.73 = 1.33
    "hip_1": 0.75, "hip_2": 0.71, "upper_leg": 1.80, "lower_leg": 1.47,
    "ankle_1": 0.40, "ankle_2": 0.20, "foot": 0.73,
}

# (lower_deg, upper_deg, effort_Nm, velocity_rad_s)
LIMITS = {
    "torso_pitch": (-20.0, 70.0, 40.0, 2.5), "torso_roll": (-30.0, 30.0, 40.0, 2.5),
    "torso_yaw": (-50.0, 50.0, 30.0, 2.5),
    "neck_pitch": (-40.0, 30.0, 10.0, 3.0), "neck_roll": (-20.0, 20.0, 10.0, 3.0),
    "neck_yaw": (-45.0, 45.0, 10.0, 3.0),
    "shoulder_pitch": (-95.5, 10.0, 30.0, 3.5), "shoulder_roll": (0.0, 160.8, 30.0, 3.5),
    "shoulder_yaw": (-37.0, 80.0, 20.0, 3.5), "elbow": (15.0, 106.0, 20.0, 3.5),
    "wrist_prosup": (-60.0, 60.0, 5.0, 3.0), "wrist_pitch": (-80.0, 25.0, 5.0, 3.0),
    "wrist_yaw": (-20.0, 25.0, 5.0, 3.0),
    "hip_pitch": (-45.0, 134.0, 55.0, 5.1), "hip_roll": (-20.0, 120.0, 55.0, 5.1),
    "hip_yaw": (-80.0, 80.0, 37.0, 7.6), "knee": (-124.0, 4.0, 55.0, 5.1),
    "ankle_pitch": (-35.0, 35.0, 45.0, 7.6), "ankle_roll": (-25.0, 25.0, 37.0, 7.6),
}


def limit(key, limits=None):
    lo, hi, eff, vel = (limits or LIMITS)[key]
    return (D(lo), D(hi), eff, vel)


def body(model, name, mass_key, com, inertia, vis=None, masses=None):
    """Add a link with mass MASS[mass_key] (or masses[mass_key]), COM com (link frame) and inertia about
    the COM."""
    m = (masses or MASS)[mass_key]
    check_inertia(name, inertia)
    link = model.add_link(Link(name, Inertial(m, Tf.xyz_rpy(com), inertia)))
    if vis is not None:
        link.visuals.append(vis)
    return link


def frame(model, name, parent, xyz, rpy=(0.0, 0.0, 0.0), jname=None):
    model.add_link(Link(name))
    model.add_joint(Joint(jname or (name + "_fixed_joint"), "fixed", parent, name,
                          Tf.xyz_rpy(xyz, rpy)))


def revolute(model, name, parent, child, xyz, axis, key, limits=None):
    model.add_joint(Joint(name, "revolute", parent, child, Tf.xyz_rpy(xyz), axis, limit(key, limits)))


def build_base():
    m = Model("icub-2.5-telewalk")

    # Pelvis (floating base). COM slightly below the root origin, between the hip axes.
    pel = body(m, "root_link", "root_link", (0.0, 0.0, -0.060),
               box_inertia(MASS["root_link"], 0.11, 0.20, 0.13))
    pel.visuals.append((Tf.xyz_rpy((0.0, 0.0, -0.060)), ("box", 0.11, 0.20, 0.13)))

    # Torso: pitch and roll at the pelvis top, yaw 0.032 above.
    revolute(m, "torso_pitch", "root_link", "torso_1", (0.0, 0.0, 0.0), (0, 1, 0), "torso_pitch")
    body(m, "torso_1", "torso_1", (0.0, 0.0, 0.010), cyl_inertia(MASS["torso_1"], 0.035, 0.09, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.035, 0.09)))
    revolute(m, "torso_roll", "torso_1", "torso_2", (0.0, 0.0, 0.0), (1, 0, 0), "torso_roll")
    body(m, "torso_2", "torso_2", (0.0, 0.0, 0.020), cyl_inertia(MASS["torso_2"], 0.03, 0.07, "x"),
         (Tf.xyz_rpy((0.0, 0.0, 0.016), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.03, 0.07)))
    revolute(m, "torso_yaw", "torso_2", "upper_torso", (0.0, 0.0, TORSO_YAW_Z), (0, 0, 1),
             "torso_yaw")
    ut = body(m, "upper_torso", "upper_torso", (-0.010, 0.0, 0.085),
              box_inertia(MASS["upper_torso"], 0.12, 0.20, 0.19))
    ut.visuals.append((Tf.xyz_rpy((-0.010, 0.0, 0.085)), ("box", 0.12, 0.20, 0.19)))
    frame(m, "chest", "upper_torso", (0.0, 0.0, 0.090))

    # Neck and head
    revolute(m, "neck_pitch", "upper_torso", "neck_1", (0.0, 0.0, NECK_Z - TORSO_YAW_Z),
             (0, -1, 0), "neck_pitch")
    body(m, "neck_1", "neck_1", (0.0, 0.0, 0.005), cyl_inertia(MASS["neck_1"], 0.02, 0.05, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.02, 0.05)))
    revolute(m, "neck_roll", "neck_1", "neck_2", (0.0, 0.0, 0.0), (1, 0, 0), "neck_roll")
    body(m, "neck_2", "neck_2", (0.0, 0.0, 0.015), cyl_inertia(MASS["neck_2"], 0.02, 0.03, "z"),
         (Tf.xyz_rpy((0.0, 0.0, 0.015)), ("cylinder", 0.02, 0.03)))
    revolute(m, "neck_yaw", "neck_2", "head_link", (0.0, 0.0, NECK_YAW_DZ), (0, 0, 1), "neck_yaw")
    body(m, "head_link", "head_link", (0.015, 0.0, 0.075), sphere_inertia(MASS["head_link"], 0.085),
         (Tf.xyz_rpy((0.010, 0.0, 0.100)), ("sphere", 0.090)))
    frame(m, "head", "head_link", HEAD_FRAME)

    for side, s in (("l", 1.0), ("r", -1.0)):
        build_arm(m, side, s)
    for side, s in (("l", 1.0), ("r", -1.0)):
        build_leg(m, side, s)
    return m


def build_arm(m, side, s):
    p = side + "_"
    # pitch axes shared, roll/yaw axes mirrored (s = +1 left, -1 right)
    revolute(m, p + "shoulder_pitch", "upper_torso", p + "shoulder_1",
             (0.0, s * SHOULDER_Y, SHOULDER_Z - TORSO_YAW_Z), (0, 1, 0), "shoulder_pitch")
    body(m, p + "shoulder_1", "shoulder_1", (0.0, s * 0.010, 0.0),
         cyl_inertia(MASS["shoulder_1"], 0.030, 0.06, "y"),
         (Tf.xyz_rpy((0.0, s * 0.01, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.03, 0.06)))
    revolute(m, p + "shoulder_roll", p + "shoulder_1", p + "shoulder_2", (0.0, 0.0, 0.0),
             (s, 0, 0), "shoulder_roll")
    body(m, p + "shoulder_2", "shoulder_2", (0.0, 0.0, -0.020),
         cyl_inertia(MASS["shoulder_2"], 0.030, 0.06, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.02), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.03, 0.06)))
    revolute(m, p + "shoulder_yaw", p + "shoulder_2", p + "upper_arm", (0.0, 0.0, 0.0),
             (0, 0, -s), "shoulder_yaw")
    body(m, p + "upper_arm", "upper_arm", (0.0, 0.0, -0.075),
         cyl_inertia(MASS["upper_arm"], 0.030, UPPER_ARM, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -UPPER_ARM / 2)), ("cylinder", 0.03, UPPER_ARM)))
    revolute(m, p + "elbow", p + "upper_arm", p + "elbow_1", (0.0, 0.0, -UPPER_ARM),
             (0, -1, 0), "elbow")
    body(m, p + "elbow_1", "elbow_1", (0.0, 0.0, 0.0), sphere_inertia(MASS["elbow_1"], 0.025),
         (Tf(), ("sphere", 0.025)))
    revolute(m, p + "wrist_prosup", p + "elbow_1", p + "forearm", (0.0, 0.0, 0.0),
             (0, 0, -s), "wrist_prosup")
    body(m, p + "forearm", "forearm", (0.0, 0.0, -0.060),
         cyl_inertia(MASS["forearm"], 0.025, FOREARM, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -FOREARM / 2)), ("cylinder", 0.025, FOREARM)))
    revolute(m, p + "wrist_pitch", p + "forearm", p + "wrist_1", (0.0, 0.0, -FOREARM),
             (0, 1, 0), "wrist_pitch")
    body(m, p + "wrist_1", "wrist_1", (0.0, 0.0, 0.0), sphere_inertia(MASS["wrist_1"], 0.015),
         (Tf(), ("sphere", 0.015)))
    revolute(m, p + "wrist_yaw", p + "wrist_1", p + "hand_link", (0.0, 0.0, 0.0),
             (s, 0, 0), "wrist_yaw")
    body(m, p + "hand_link", "hand_link", (0.0, 0.0, -0.045),
         box_inertia(MASS["hand_link"], 0.065, 0.025, 0.09),
         (Tf.xyz_rpy((0.0, 0.0, -0.045)), ("box", 0.065, 0.025, 0.09)))
    # palm centre, on the palm surface (the side facing the body when the arm hangs)
    frame(m, p + "hand", p + "hand_link", (0.0, -s * 0.0125, -0.050))


def build_leg(m, side, s):
    p = side + "_"
    revolute(m, p + "hip_pitch", "root_link", p + "hip_1", (0.0, s * HIP_Y, HIP_Z), (0, -1, 0),
             "hip_pitch")
    body(m, p + "hip_1", "hip_1", (0.0, s * 0.005, 0.0),
         cyl_inertia(MASS["hip_1"], 0.040, 0.07, "y"),
         (Tf.xyz_rpy((0.0, s * 0.005, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.04, 0.07)))
    revolute(m, p + "hip_roll", p + "hip_1", p + "hip_2", (0.0, 0.0, 0.0), (s, 0, 0), "hip_roll")
    body(m, p + "hip_2", "hip_2", (0.0, 0.0, -0.030),
         cyl_inertia(MASS["hip_2"], 0.040, 0.08, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.03), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.04, 0.08)))
    revolute(m, p + "hip_yaw", p + "hip_2", p + "upper_leg", (0.0, 0.0, 0.0), (0, 0, s),
             "hip_yaw")
    body(m, p + "upper_leg", "upper_leg", (0.0, 0.0, -0.110),
         cyl_inertia(MASS["upper_leg"], 0.045, THIGH, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -THIGH / 2)), ("cylinder", 0.045, THIGH)))
    revolute(m, p + "knee", p + "upper_leg", p + "lower_leg", (0.0, 0.0, -THIGH), (0, -1, 0),
             "knee")
    body(m, p + "lower_leg", "lower_leg", (0.0, 0.0, -0.090),
         cyl_inertia(MASS["lower_leg"], 0.040, SHANK, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -SHANK / 2)), ("cylinder", 0.04, SHANK)))
    revolute(m, p + "ankle_pitch", p + "lower_leg", p + "ankle_1", (0.0, 0.0, -SHANK),
             (0, 1, 0), "ankle_pitch")
    body(m, p + "ankle_1", "ankle_1", (0.0, 0.0, 0.0), cyl_inertia(MASS["ankle_1"], 0.03, 0.07, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.03, 0.07)))
    revolute(m, p + "ankle_roll", p + "ankle_1", p + "ankle_2", (0.0, 0.0, 0.0), (s, 0, 0),
             "ankle_roll")
    body(m, p + "ankle_2", "ankle_2", (0.0, 0.0, -0.015),
         cyl_inertia(MASS["ankle_2"], 0.025, 0.06, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.015), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.025, 0.06)))
    # Foot body welded to the ankle roll link; the sole frame lies 0.0645 below the ankle axes.
    m.add_joint(Joint(p + "foot_fixed_joint", "fixed", p + "ankle_2", p + "foot", Tf()))
    y0, y1 = SOLE_Y_LEFT if s > 0 else (-SOLE_Y_LEFT[1], -SOLE_Y_LEFT[0])
    cx, cy = 0.5 * (SOLE_X[0] + SOLE_X[1]), 0.5 * (y0 + y1)
    lx, ly = SOLE_X[1] - SOLE_X[0], y1 - y0
    foot_h = 0.035
    foot = body(m, p + "foot", "foot", (cx, cy, -ANKLE_TO_SOLE + foot_h / 2),
                box_inertia(MASS["foot"], lx, ly, foot_h))
    foot.visuals.append((Tf.xyz_rpy((cx, cy, -ANKLE_TO_SOLE + SOLE_THICKNESS / 2)),
                         ("box", lx, ly, SOLE_THICKNESS)))
    foot.collisions.append((Tf.xyz_rpy((cx, cy, -ANKLE_TO_SOLE + SOLE_THICKNESS / 2)),
                            ("box", lx, ly, SOLE_THICKNESS)))
    frame(m, p + "sole", p + "foot", (0.0, 0.0, -ANKLE_TO_SOLE))


# ----------------------------------------------------------------------------------------------
# Realistic variant


def inertial_in_link(inertial):
    """(mass, COM, inertia about COM in link axes)."""
    R = inertial.origin.R
    return (inertial.mass, list(inertial.origin.t), mat_mul(R, mat_mul(inertial.inertia, transpose(R))))


def split_mass(model, body_name, parts):
    """Move parts of a body's mass onto fixed child links without changing the body's total mass,
    COM or inertia. parts: list of (name, parent, Tf in parent, mass, com_local, inertia_local);
    parent is body_name or an earlier part (fixed chains)."""
    blink = model.link_by_name[body_name]
    m, c, I = inertial_in_link(blink.inertial)
    Ic_total = I
    pose_in_body = {body_name: Tf()}
    sum_m, sum_mc = 0.0, [0.0, 0.0, 0.0]
    parts_I = [[0.0] * 3 for _ in range(3)]
    records = []
    for (name, parent, tf, pm, pcom, pI) in parts:
        pose = pose_in_body[parent] * tf
        pose_in_body[name] = pose
        if pm > 0.0:
            check_inertia(name, pI)
            cb = pose.apply(pcom)
            Ib = mat_mul(pose.R, mat_mul(pI, transpose(pose.R)))
            records.append((pm, cb, Ib))
            sum_m += pm
            sum_mc = [a + pm * b for a, b in zip(sum_mc, cb)]
        link = Link(name, Inertial(pm, Tf.xyz_rpy(pcom), pI) if pm > 0.0 else None)
        model.add_link(link)
        model.add_joint(Joint(name + "_fixed_joint", "fixed", parent, name, tf))
    mr = m - sum_m
    if mr <= 0.0:
        raise ValueError("split of %s leaves no mass" % body_name)
    cr = [(m * a - b) / mr for a, b in zip(c, sum_mc)]
    # Inertia about the body's COM: I_total = sum(I_i + steiner(m_i, c_i - c)) + I_r + steiner(mr, cr - c)
    for (pm, cb, Ib) in records:
        parts_I = mat_add(parts_I, Ib)
        parts_I = mat_add(parts_I, steiner(pm, [a - b for a, b in zip(cb, c)]))
    Ir = mat_add(mat_add(Ic_total, parts_I, -1.0), steiner(mr, [a - b for a, b in zip(cr, c)]), -1.0)
    Ir = [[0.5 * (Ir[i][j] + Ir[j][i]) for j in range(3)] for i in range(3)]
    check_inertia(body_name + " (remainder)", Ir)
    blink.inertial = Inertial(mr, Tf.xyz_rpy(cr), Ir)
    return pose_in_body


def change_link_frame(model, link_name, Q):
    """Re-express a link in a new frame F' = F * Q; the physical robot is unchanged."""
    link = model.link_by_name[link_name]
    Qi = Q.inv()
    pj = model.parent_joint(link_name)
    if pj is not None:
        pj.origin = pj.origin * Q
        if pj.axis is not None:
            pj.axis = mat_vec(transpose(Q.R), pj.axis)
    for cj in model.child_joints(link_name):
        cj.origin = Qi * cj.origin
    if link.inertial is not None:
        link.inertial.origin = Qi * link.inertial.origin
    link.visuals = [(Qi * tf, g) for tf, g in link.visuals]
    link.collisions = [(Qi * tf, g) for tf, g in link.collisions]


def move_frame(model, frame_name, new_parent, pose_of_new_parent_in_old_parent):
    """Re-attach a fixed frame to another fixed link of the same body, keeping its pose."""
    j = model.parent_joint(frame_name)
    j.origin = pose_of_new_parent_in_old_parent.inv() * j.origin
    j.parent = new_parent


def build_realistic():
    m = build_base()
    m.name = "iCub-2.5-telewalk-realistic"

    # 1) Mass carried by fixed chains (merging must add them back correctly).
    bi = box_inertia
    split_mass(m, "root_link", [
        ("root_link_battery_mount", "root_link", Tf.xyz_rpy((-0.04, 0.0, -0.03), (0.0, 0.3, 0.0)),
         0.35, (0.0, 0.0, -0.01), bi(0.35, 0.08, 0.12, 0.03)),
        ("root_link_battery", "root_link_battery_mount",
         Tf.xyz_rpy((0.0, 0.02, -0.03), (0.2, 0.0, 0.5)), 0.60, (0.01, 0.0, 0.0),
         bi(0.60, 0.06, 0.10, 0.04)),
        ("root_link_imu_board", "root_link", Tf.xyz_rpy((0.02, 0.0, 0.01), (math.pi, 0.0, 0.0)),
         0.05, (0.0, 0.0, 0.0), bi(0.05, 0.04, 0.04, 0.01)),
    ])
    split_mass(m, "upper_torso", [
        ("chest_board_mount", "upper_torso", Tf.xyz_rpy((-0.05, 0.0, 0.10), (0.0, -0.4, 0.1)),
         0.0, None, None),  # massless link inside a fixed chain that carries mass
        ("chest_pc104", "chest_board_mount", Tf.xyz_rpy((0.02, 0.0, 0.0), (0.0, 0.0, math.pi / 2)),
         0.80, (0.0, 0.0, 0.0), bi(0.80, 0.10, 0.10, 0.04)),
        ("chest_skin_mount", "upper_torso", Tf.xyz_rpy((0.05, 0.0, 0.08), (0.0, 0.2, 0.0)),
         0.10, (0.0, 0.0, 0.0), bi(0.10, 0.01, 0.12, 0.10)),
    ])
    split_mass(m, "head_link", [
        ("head_eyes_tilt_link", "head_link", Tf.xyz_rpy((0.05, 0.0, 0.07), (0.0, 0.0, 0.0)),
         0.12, (0.0, 0.0, 0.0), bi(0.12, 0.03, 0.09, 0.02)),
        ("head_l_eye_link", "head_eyes_tilt_link", Tf.xyz_rpy((0.0, 0.034, 0.0), (0.0, 0.0, 0.3)),
         0.04, (0.01, 0.0, 0.0), cyl_inertia(0.04, 0.012, 0.03, "x")),
        ("head_r_eye_link", "head_eyes_tilt_link", Tf.xyz_rpy((0.0, -0.034, 0.0), (0.0, 0.0, -0.3)),
         0.04, (0.01, 0.0, 0.0), cyl_inertia(0.04, 0.012, 0.03, "x")),
    ])
    for side, s in (("l", 1.0), ("r", -1.0)):
        p = side + "_"
        split_mass(m, p + "upper_leg", [
            (p + "leg_ft_sensor_body", p + "upper_leg",
             Tf.xyz_rpy((0.0, 0.0, -0.04), (0.0, 0.0, s * 1.2)), 0.20, (0.0, 0.0, 0.0),
             cyl_inertia(0.20, 0.035, 0.03, "z")),
        ])
        poses = split_mass(m, p + "foot", [
            (p + "foot_ft_sensor_body", p + "foot",
             Tf.xyz_rpy((0.0, 0.0, -0.04), (0.0, 0.0, -s * 0.8)), 0.15, (0.0, 0.0, 0.0),
             cyl_inertia(0.15, 0.035, 0.02, "z")),
            (p + "foot_plate", p + "foot_ft_sensor_body",
             Tf.xyz_rpy((0.0, 0.0, -0.0145), (0.0, 0.0, s * 0.8)), 0.18,
             (0.0315, s * 0.004, -0.005), bi(0.18, 0.19, 0.09, 0.005)),
            (p + "foot_sole_skin", p + "foot_plate", Tf.xyz_rpy((0.03, 0.0, -0.01), (0.0, 0.0, 0.0)),
             0.02, (0.0, 0.0, 0.0), bi(0.02, 0.18, 0.09, 0.002)),
        ])
        # the real robot's sole frame hangs below the foot plate
        move_frame(m, p + "sole", p + "foot_plate", poses[p + "foot_plate"])
        split_mass(m, p + "upper_arm", [
            (p + "arm_ft_sensor_body", p + "upper_arm",
             Tf.xyz_rpy((0.0, 0.0, -0.03), (0.0, 0.0, s * 0.5)), 0.08, (0.0, 0.0, 0.0),
             cyl_inertia(0.08, 0.025, 0.02, "z")),
        ])
        hparts = [(p + "palm", p + "hand_link", Tf.xyz_rpy((0.0, 0.0, -0.04), (0.0, 0.0, s * 0.25)),
                   0.04, (0.0, 0.0, 0.0), bi(0.04, 0.05, 0.01, 0.05))]
        for k in range(5):
            hparts.append((p + "hand_finger_%d_proximal" % k, p + "palm",
                           Tf.xyz_rpy((0.02 - 0.01 * k, 0.0, -0.03), (0.1 * k, 0.0, 0.0)),
                           0.006, (0.0, 0.0, -0.01), cyl_inertia(0.006, 0.006, 0.02, "z")))
            hparts.append((p + "hand_finger_%d_distal" % k, p + "hand_finger_%d_proximal" % k,
                           Tf.xyz_rpy((0.0, 0.0, -0.02), (0.0, 0.2, 0.0)),
                           0.003, (0.0, 0.0, -0.008), cyl_inertia(0.003, 0.005, 0.016, "z")))
            hparts.append((p + "hand_fingertip_%d" % k, p + "hand_finger_%d_distal" % k,
                           Tf.xyz_rpy((0.0, 0.0, -0.016)), 0.0, None, None))
        split_mass(m, p + "hand_link", hparts)

    # 2) Massless sensor frames (IMUs, F/T frames, skin patches, DH frames, cameras).
    def sensor(name, parent, xyz, rpy=(0.0, 0.0, 0.0)):
        frame(m, name, parent, xyz, rpy)

    sensor("root_link_imu_frame", "root_link_imu_board", (0.0, 0.0, 0.005), (0.0, 0.0, math.pi / 2))
    sensor("root_link_imu_acc_1x1", "root_link_imu_frame", (0.001, 0.0, 0.0))
    sensor("waist_imu_0", "root_link", (0.0, 0.0, -0.02), (math.pi, 0.0, math.pi))
    sensor("chest_imu_0", "upper_torso", (0.02, 0.0, 0.13), (0.0, math.pi / 2, 0.0))
    sensor("head_imu_0", "head_link", (0.03, 0.0, 0.09), (math.pi / 2, 0.0, -math.pi / 2))
    sensor("l_eye_camera", "head_l_eye_link", (0.02, 0.0, 0.0), (-math.pi / 2, 0.0, -math.pi / 2))
    sensor("r_eye_camera", "head_r_eye_link", (0.02, 0.0, 0.0), (-math.pi / 2, 0.0, -math.pi / 2))
    for k in range(6):
        sensor("chest_skin_patch_%d" % k, "chest_skin_mount",
               (0.005, -0.06 + 0.013 * k, -0.04 + 0.01 * (k % 4)), (0.0, -math.pi / 2, 0.1 * k))
    for k in range(4):
        sensor("torso_dh_frame_%d" % k, ["root_link", "torso_1", "torso_2", "upper_torso"][k],
               (0.0, 0.0, 0.0), (math.pi / 2 * (k % 2), -math.pi / 2, 0.0))
    for side, s in (("l", 1.0), ("r", -1.0)):
        p = side + "_"
        sensor(p + "leg_ft_sensor", p + "leg_ft_sensor_body", (0.0, 0.0, 0.0), (math.pi, 0.0, 0.0))
        sensor(p + "foot_ft_sensor", p + "foot_ft_sensor_body", (0.0, 0.0, 0.0), (math.pi, 0.0, 0.0))
        sensor(p + "arm_ft_sensor", p + "arm_ft_sensor_body", (0.0, 0.0, 0.0), (0.0, math.pi, 0.0))
        sensor(p + "foot_imu_0", p + "foot_plate", (0.05, 0.0, 0.01), (0.0, 0.0, math.pi))
        sensor(p + "foot_front", p + "foot_plate", (0.13, 0.0, -0.0025))
        sensor(p + "foot_rear", p + "foot_plate", (-0.068, 0.0, -0.0025))
        for k in range(4):
            sensor(p + "foot_sole_taxel_%d" % k, p + "foot_sole_skin",
                   (-0.06 + 0.03 * k, s * 0.01 * (k % 3), -0.001), (math.pi, 0.0, 0.0))
        for k in range(6):
            sensor(p + "upper_leg_skin_%d" % k, p + "upper_leg",
                   (0.045 * math.cos(k * math.pi / 4), 0.045 * math.sin(k * math.pi / 4), -0.05 - 0.015 * k),
                   (0.0, math.pi / 2, k * math.pi / 4))
        for k in range(6):
            sensor(p + "lower_leg_skin_%d" % k, p + "lower_leg",
                   (0.04 * math.cos(k * math.pi / 4), 0.04 * math.sin(k * math.pi / 4), -0.04 - 0.015 * k),
                   (0.0, math.pi / 2, k * math.pi / 4))
        for k in range(5):
            sensor(p + "upper_arm_skin_%d" % k, p + "upper_arm",
                   (0.03 * math.cos(k), 0.03 * math.sin(k), -0.04 - 0.012 * k), (0.0, math.pi / 2, k))
        for k in range(6):
            sensor(p + "forearm_skin_%d" % k, p + "forearm",
                   (0.025 * math.cos(k), 0.025 * math.sin(k), -0.02 - 0.012 * k), (0.0, math.pi / 2, k))
        for k in range(4):
            sensor(p + "palm_skin_%d" % k, p + "palm", (0.01 * k - 0.015, -s * 0.006, -0.01),
                   (s * math.pi / 2, 0.0, 0.0))
        dh_parents = ["hip_1", "hip_2", "upper_leg", "lower_leg", "ankle_1", "ankle_2"]
        for k, lk in enumerate(dh_parents):
            sensor(p + "leg_dh_frame_%d" % k, p + lk, (0.0, 0.0, 0.0), (math.pi / 2, 0.0, k * 0.5))
        arm_parents = ["shoulder_1", "shoulder_2", "upper_arm", "elbow_1", "forearm", "wrist_1",
                       "hand_link"]
        for k, lk in enumerate(arm_parents):
            sensor(p + "arm_dh_frame_%d" % k, p + lk, (0.0, 0.0, 0.0), (-math.pi / 2, k * 0.3, 0.0))
        sensor(p + "hand_dh_frame", p + "hand_link", (0.0, 0.0, -0.0625), (0.0, math.pi, 0.0))
        sensor(p + "elbow_imu", p + "forearm", (0.0, 0.0, -0.03), (0.0, 0.0, math.pi / 3))

    # 3) Re-express bodies in other frames: root x backward / y right, plus twisted link frames.
    change_link_frame(m, "root_link", Tf(rot_z(math.pi)))
    twists = {
        "upper_torso": (0.0, 0.0, math.pi), "torso_1": (math.pi / 2, 0.0, 0.0),
        "l_upper_leg": (math.pi, 0.0, math.pi / 2), "r_upper_leg": (math.pi, 0.0, -math.pi / 2),
        "l_lower_leg": (math.pi, 0.0, 0.0), "r_lower_leg": (math.pi, 0.0, 0.0),
        "l_foot": (0.0, 0.0, math.pi), "r_foot": (0.0, 0.0, math.pi),
        "l_upper_arm": (0.3, -0.2, 1.0), "r_forearm": (-0.3, 0.2, -1.0),
        "head_link": (0.0, -math.pi / 2, 0.0), "l_hip_2": (0.0, 0.0, 0.4),
    }
    for name, rpy in twists.items():
        change_link_frame(m, name, Tf.xyz_rpy((0.0, 0.0, 0.0), rpy))

    # 4) Mesh-only geometry, links without <inertial> stay without it.
    for link in m.links:
        has_geom = bool(link.visuals or link.collisions)
        link.visuals = []
        link.collisions = []
        if has_geom or link.name.endswith(("_body", "_plate", "_mount", "_battery", "_pc104")):
            mesh = "package://icub/meshes/sim_%s_prt.stl" % link.name
            link.visuals.append((Tf(), ("mesh", mesh, 0.001)))
            link.collisions.append((Tf(), ("mesh", mesh, 0.001)))
    return m


# ----------------------------------------------------------------------------------------------
# Output


def fmt(x):
    if abs(x) < 5e-16:
        x = 0.0
    s = repr(float(x))  # shortest text that reads back as the same double
    if s.endswith(".0"):
        s = s[:-2]
    return "0" if s in ("-0", "0") else s


def origin_xml(tf, indent):
    rpy = mat_to_rpy(tf.R)
    return '%s<origin xyz="%s" rpy="%s"/>\n' % (indent, " ".join(fmt(v) for v in tf.t),
                                                 " ".join(fmt(v) for v in rpy))


def geom_xml(g):
    if g[0] == "box":
        return '<box size="%s %s %s"/>' % (fmt(g[1]), fmt(g[2]), fmt(g[3]))
    if g[0] == "cylinder":
        return '<cylinder radius="%s" length="%s"/>' % (fmt(g[1]), fmt(g[2]))
    if g[0] == "sphere":
        return '<sphere radius="%s"/>' % fmt(g[1])
    if g[0] == "mesh":
        return '<mesh filename="%s" scale="%s %s %s"/>' % (g[1], fmt(g[2]), fmt(g[2]), fmt(g[2]))
    raise ValueError(g)


def to_xml(m, realistic, header=None):
    out = ['<?xml version="1.0"?>\n']
    if header is not None:
        out.append(header)
    elif realistic:
        out.append("<!-- Generated by models/icub/generate_icub_urdf.py (variant realistic).\n"
                   "     The same physical robot as icub.urdf, described like a real robot's URDF:\n"
                   "     root_link x backward / y right / z up, sensor frames, mass on fixed chains,\n"
                   "     mesh-only geometry (the meshes are not shipped). For loader tests only. -->\n")
    else:
        out.append("<!-- Generated by models/icub/generate_icub_urdf.py. Do not edit by hand.\n"
                   "     iCub-2.5-like humanoid for telewalk. root_link (pelvis): x forward, y left,\n"
                   "     z up. Units: m, kg, rad. Every link frame is parallel to root_link at the\n"
                   "     zero posture. -->\n")
    out.append('<robot name="%s">\n' % m.name)
    if not realistic:
        out.append('  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>\n')
        out.append('  <material name="dark"><color rgba="0.25 0.25 0.3 1"/></material>\n')
    for link in m.links:
        out.append('  <link name="%s">\n' % link.name)
        if link.inertial is not None:
            I = link.inertial.inertia
            out.append("    <inertial>\n")
            out.append(origin_xml(link.inertial.origin, "      "))
            out.append('      <mass value="%s"/>\n' % fmt(link.inertial.mass))
            out.append('      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>\n'
                       % (fmt(I[0][0]), fmt(I[0][1]), fmt(I[0][2]), fmt(I[1][1]), fmt(I[1][2]),
                          fmt(I[2][2])))
            out.append("    </inertial>\n")
        for tf, g in link.visuals:
            out.append("    <visual>\n")
            out.append(origin_xml(tf, "      "))
            out.append("      <geometry>%s</geometry>\n" % geom_xml(g))
            if not realistic:
                mat = "dark" if ("foot" in link.name or "hand" in link.name or "head" in link.name) \
                    else "grey"
                out.append('      <material name="%s"/>\n' % mat)
            out.append("    </visual>\n")
        for tf, g in link.collisions:
            out.append("    <collision>\n")
            out.append(origin_xml(tf, "      "))
            out.append("      <geometry>%s</geometry>\n" % geom_xml(g))
            out.append("    </collision>\n")
        out.append("  </link>\n")
    for j in m.joints:
        out.append('  <joint name="%s" type="%s">\n' % (j.name, j.type))
        out.append(origin_xml(j.origin, "    "))
        out.append('    <parent link="%s"/>\n' % j.parent)
        out.append('    <child link="%s"/>\n' % j.child)
        if j.type == "revolute":
            out.append('    <axis xyz="%s"/>\n' % " ".join(fmt(v) for v in j.axis))
            lo, hi, eff, vel = j.limit
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>\n'
                       % (fmt(lo), fmt(hi), fmt(eff), fmt(vel)))
            if realistic:
                out.append('    <dynamics damping="0.06" friction="0"/>\n')
        out.append("  </joint>\n")
    if realistic:
        for j in m.joints:
            if j.type == "revolute":
                out.append('  <transmission name="%s_transmission">\n'
                           '    <type>transmission_interface/SimpleTransmission</type>\n'
                           '    <joint name="%s"><hardwareInterface>EffortJointInterface'
                           '</hardwareInterface></joint>\n'
                           '    <actuator name="%s_motor"><mechanicalReduction>100'
                           '</mechanicalReduction></actuator>\n'
                           '  </transmission>\n' % (j.name, j.name, j.name))
        out.append('  <gazebo reference="l_foot_plate"><mu1>0.9</mu1><mu2>0.9</mu2></gazebo>\n')
        out.append('  <gazebo reference="r_foot_plate"><mu1>0.9</mu1><mu2>0.9</mu2></gazebo>\n')
    out.append("</robot>\n")
    return "".join(out)


def write_urdf(model, out, realistic=False, header=None):
    """Write the model's URDF to out and say what was written (links, joints, mass) on stderr."""
    with open(out, "w") as f:
        f.write(to_xml(model, realistic, header=header))
    nrev = sum(1 for j in model.joints if j.type == "revolute")
    sys.stderr.write("wrote %s: %d links, %d joints (%d revolute), mass %.6f kg\n"
                     % (out, len(model.links), len(model.joints), nrev, model.total_mass()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", choices=["base", "realistic"], default="base")
    ap.add_argument("--out", default=None, help="output path (default: models/icub/icub.urdf "
                    "next to this script; required for --variant realistic)")
    args = ap.parse_args(argv)
    if args.variant == "realistic":
        if not args.out:
            ap.error("--variant realistic needs --out PATH")
        model = build_realistic()
    else:
        model = build_base()
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "icub.urdf")
    write_urdf(model, out, args.variant == "realistic")
    return 0


if __name__ == "__main__":
    sys.exit(main())

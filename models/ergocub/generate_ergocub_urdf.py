#!/usr/bin/python3
"""Generate telewalk's ergoCub-class humanoid URDF (standard library only).

Usage:
  generate_ergocub_urdf.py              -> writes models/ergocub/ergocub.urdf
  generate_ergocub_urdf.py --out PATH   -> writes PATH

A second, larger robot for telewalk, built with the iCub generator's model classes, inertia helpers
and URDF writer (models/icub/generate_icub_urdf.py), with its own proportions (FACTS.md section 7:
ergoCub class, about 1.5 m tall and 56-57 kg):
  - root_link (pelvis) x forward, y left, z up; every link frame parallel to it at the zero posture;
  - hips 0.17 m apart, thigh 0.31, shank 0.31, ankle to sole 0.075; shoulders 0.38 m apart,
    0.40 m above the pelvis, upper arm 0.22, forearm 0.21; top of the head 1.50 m above the soles;
  - hand frames l_hand_palm / r_hand_palm; 15 finger joints per hand (thumb, index, middle, ring,
    pinkie, each proximal / middle / distal) whose limits exclude 0, so the robot TOML must lock them
    at a value inside their range;
  - the soles: two collision boxes per foot, 0.117 x 0.1 x 0.006 m, on the fixed links
    l_foot_front / l_foot_rear, their bottom faces 2 mm above the sole frame (as on the real robot);
  - the neck joints carry placeholder limits (effort 1e9, velocity 5e4) as real URDFs do.
Joint names and axis signs follow the iCub model (see models/icub/README.md).
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ beside the shipped models
sys.path.insert(0, os.path.join(HERE, "..", "icub"))
import generate_icub_urdf as G  # noqa: E402  (the iCub generator's model classes and URDF writer)
Tf, Link, Joint, Inertial, Model = G.Tf, G.Link, G.Joint, G.Inertial, G.Model
box_inertia, cyl_inertia, sphere_inertia = G.box_inertia, G.cyl_inertia, G.sphere_inertia
D = math.radians

# Proportions (m)
HIP_Y = 0.085
HIP_Z = -0.090
THIGH = 0.310
SHANK = 0.310
ANKLE_TO_SOLE = 0.075
SHOULDER_Y = 0.190
SHOULDER_Z = 0.400
TORSO_YAW_Z = 0.060
UPPER_ARM = 0.220
FOREARM = 0.210
NECK_Z = 0.490
NECK_YAW_DZ = 0.040
HEAD_FRAME = (0.090, 0.0, 0.110)
# Foot: two boxes, front and rear, 0.117 x 0.1 x 0.006, bottoms 2 mm above the sole plane.
FOOT_BOX = (0.117, 0.100, 0.006)
FOOT_BOX_LIFT = 0.002
FOOT_REAR_X = -0.0265      # box centres in the sole frame
FOOT_FRONT_X = 0.0905

MASS = {
    "root_link": 7.20, "torso_1": 0.80, "torso_2": 1.00, "upper_torso": 10.00,
    "neck_1": 0.30, "neck_2": 0.30, "head_link": 3.20,
    "shoulder_1": 0.70, "shoulder_2": 0.70, "upper_arm": 1.50, "elbow_1": 0.20,
    "forearm": 1.20, "wrist_1": 0.10, "hand_link": 0.45, "finger": 0.012,
    "hip_1": 1.10, "hip_2": 1.20, "upper_leg": 4.40, "lower_leg": 3.00,
    "ankle_1": 0.50, "ankle_2": 0.40, "foot": 1.10, "foot_box": 0.10,
}

# Joint ranges and velocity limits as the iCub model's; efforts scaled for the heavier robot, and the
# neck's limits left as placeholders (effort 1e9 N m, velocity 5e4 rad/s), as real URDFs carry them.
EFFORT_SCALE = 2.4
LIMITS = {k: (lo, hi, eff * EFFORT_SCALE, vel) for k, (lo, hi, eff, vel) in G.LIMITS.items()}
for _k in ("neck_pitch", "neck_roll", "neck_yaw"):
    LIMITS[_k] = LIMITS[_k][:2] + (1e9, 5e4)
FINGERS = ("thumb", "index", "middle", "ring", "pinkie")
PHALANGES = ("prox", "mid", "dist")
FINGER_LOWER_DEG = (5.75, 3.63, 2.78)   # by phalanx: every finger range excludes 0
FINGER_UPPER_DEG = 90.0


def body(model, name, mass_key, com, inertia, vis=None):
    return G.body(model, name, mass_key, com, inertia, vis, masses=MASS)


def revolute(model, name, parent, child, xyz, axis, key):
    G.revolute(model, name, parent, child, xyz, axis, key, limits=LIMITS)


def build():
    m = Model("ergocub-class-telewalk")
    pel = body(m, "root_link", "root_link", (0.0, 0.0, -0.040), box_inertia(MASS["root_link"], 0.16, 0.26, 0.14))
    pel.visuals.append((Tf.xyz_rpy((0.0, 0.0, -0.040)), ("box", 0.16, 0.26, 0.14)))
    revolute(m, "torso_pitch", "root_link", "torso_1", (0.0, 0.0, 0.0), (0, 1, 0), "torso_pitch")
    body(m, "torso_1", "torso_1", (0.0, 0.0, 0.010), cyl_inertia(MASS["torso_1"], 0.05, 0.12, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.05, 0.12)))
    revolute(m, "torso_roll", "torso_1", "torso_2", (0.0, 0.0, 0.0), (1, 0, 0), "torso_roll")
    body(m, "torso_2", "torso_2", (0.0, 0.0, 0.030), cyl_inertia(MASS["torso_2"], 0.045, 0.10, "x"),
         (Tf.xyz_rpy((0.0, 0.0, 0.030), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.045, 0.10)))
    revolute(m, "torso_yaw", "torso_2", "upper_torso", (0.0, 0.0, TORSO_YAW_Z), (0, 0, 1), "torso_yaw")
    ut = body(m, "upper_torso", "upper_torso", (-0.045, 0.0, 0.150),
              box_inertia(MASS["upper_torso"], 0.20, 0.32, 0.36))
    ut.visuals.append((Tf.xyz_rpy((-0.015, 0.0, 0.170)), ("box", 0.20, 0.32, 0.36)))
    G.frame(m, "chest", "upper_torso", (0.0, 0.0, 0.200))

    revolute(m, "neck_pitch", "upper_torso", "neck_1", (0.0, 0.0, NECK_Z - TORSO_YAW_Z), (0, -1, 0), "neck_pitch")
    body(m, "neck_1", "neck_1", (0.0, 0.0, 0.005), cyl_inertia(MASS["neck_1"], 0.03, 0.07, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.03, 0.07)))
    revolute(m, "neck_roll", "neck_1", "neck_2", (0.0, 0.0, 0.0), (1, 0, 0), "neck_roll")
    body(m, "neck_2", "neck_2", (0.0, 0.0, 0.020), cyl_inertia(MASS["neck_2"], 0.03, 0.04, "z"),
         (Tf.xyz_rpy((0.0, 0.0, 0.020)), ("cylinder", 0.03, 0.04)))
    revolute(m, "neck_yaw", "neck_2", "head_link", (0.0, 0.0, NECK_YAW_DZ), (0, 0, 1), "neck_yaw")
    body(m, "head_link", "head_link", (0.020, 0.0, 0.100), sphere_inertia(MASS["head_link"], 0.12),
         (Tf.xyz_rpy((0.015, 0.0, 0.110)), ("sphere", 0.125)))
    G.frame(m, "head", "head_link", HEAD_FRAME)
    for side, s in (("l", 1.0), ("r", -1.0)):
        build_arm(m, side, s)
    for side, s in (("l", 1.0), ("r", -1.0)):
        build_leg(m, side, s)
    return m


def build_arm(m, side, s):
    p = side + "_"
    revolute(m, p + "shoulder_pitch", "upper_torso", p + "shoulder_1",
             (0.0, s * SHOULDER_Y, SHOULDER_Z - TORSO_YAW_Z), (0, 1, 0), "shoulder_pitch")
    body(m, p + "shoulder_1", "shoulder_1", (0.0, s * 0.015, 0.0), cyl_inertia(MASS["shoulder_1"], 0.045, 0.08, "y"),
         (Tf.xyz_rpy((0.0, s * 0.015, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.045, 0.08)))
    revolute(m, p + "shoulder_roll", p + "shoulder_1", p + "shoulder_2", (0.0, 0.0, 0.0), (s, 0, 0), "shoulder_roll")
    body(m, p + "shoulder_2", "shoulder_2", (0.0, 0.0, -0.030), cyl_inertia(MASS["shoulder_2"], 0.045, 0.08, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.03), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.045, 0.08)))
    revolute(m, p + "shoulder_yaw", p + "shoulder_2", p + "upper_arm", (0.0, 0.0, 0.0), (0, 0, -s), "shoulder_yaw")
    body(m, p + "upper_arm", "upper_arm", (0.0, 0.0, -0.100), cyl_inertia(MASS["upper_arm"], 0.045, UPPER_ARM, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -UPPER_ARM / 2)), ("cylinder", 0.045, UPPER_ARM)))
    revolute(m, p + "elbow", p + "upper_arm", p + "elbow_1", (0.0, 0.0, -UPPER_ARM), (0, -1, 0), "elbow")
    body(m, p + "elbow_1", "elbow_1", (0.0, 0.0, 0.0), sphere_inertia(MASS["elbow_1"], 0.04), (Tf(), ("sphere", 0.04)))
    revolute(m, p + "wrist_prosup", p + "elbow_1", p + "forearm", (0.0, 0.0, 0.0), (0, 0, -s), "wrist_prosup")
    body(m, p + "forearm", "forearm", (0.0, 0.0, -0.090), cyl_inertia(MASS["forearm"], 0.04, FOREARM, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -FOREARM / 2)), ("cylinder", 0.04, FOREARM)))
    revolute(m, p + "wrist_pitch", p + "forearm", p + "wrist_1", (0.0, 0.0, -FOREARM), (0, 1, 0), "wrist_pitch")
    body(m, p + "wrist_1", "wrist_1", (0.0, 0.0, 0.0), sphere_inertia(MASS["wrist_1"], 0.02), (Tf(), ("sphere", 0.02)))
    revolute(m, p + "wrist_yaw", p + "wrist_1", p + "hand", (0.0, 0.0, 0.0), (s, 0, 0), "wrist_yaw")
    body(m, p + "hand", "hand_link", (0.0, 0.0, -0.050), box_inertia(MASS["hand_link"], 0.09, 0.03, 0.10),
         (Tf.xyz_rpy((0.0, 0.0, -0.050)), ("box", 0.09, 0.03, 0.10)))
    # palm centre on the palm surface (facing the body with the arm hanging)
    G.frame(m, p + "hand_palm", p + "hand", (0.0, -s * 0.015, -0.055))
    # Fingers: 3 phalanges each, flexing about the hand's x axis (thumb: about z).
    for k, finger in enumerate(FINGERS):
        parent = p + "hand"
        xyz = (0.030 - 0.015 * k, -s * 0.010, -0.100) if finger != "thumb" else (0.035, -s * 0.015, -0.040)
        axis = (s, 0, 0) if finger != "thumb" else (0, 0, s)
        for i, ph in enumerate(PHALANGES):
            name = "%s%s_%s" % (p, finger, ph)
            link = name + "_link"
            m.add_joint(Joint(name, "revolute", parent, link, Tf.xyz_rpy(xyz), axis,
                              (D(FINGER_LOWER_DEG[i]), D(FINGER_UPPER_DEG), 1.0, 5.0)))
            body(m, link, "finger", (0.0, 0.0, -0.010), cyl_inertia(MASS["finger"], 0.007, 0.025, "z"),
                 (Tf.xyz_rpy((0.0, 0.0, -0.0125)), ("cylinder", 0.007, 0.025)))
            parent, xyz = link, (0.0, 0.0, -0.025)
        G.frame(m, "%s%s_tip" % (p, finger), parent, (0.0, 0.0, -0.025))


def build_leg(m, side, s):
    p = side + "_"
    revolute(m, p + "hip_pitch", "root_link", p + "hip_1", (0.0, s * HIP_Y, HIP_Z), (0, -1, 0), "hip_pitch")
    body(m, p + "hip_1", "hip_1", (0.0, s * 0.010, 0.0), cyl_inertia(MASS["hip_1"], 0.055, 0.09, "y"),
         (Tf.xyz_rpy((0.0, s * 0.01, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.055, 0.09)))
    revolute(m, p + "hip_roll", p + "hip_1", p + "hip_2", (0.0, 0.0, 0.0), (s, 0, 0), "hip_roll")
    body(m, p + "hip_2", "hip_2", (0.0, 0.0, -0.040), cyl_inertia(MASS["hip_2"], 0.055, 0.10, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.04), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.055, 0.10)))
    revolute(m, p + "hip_yaw", p + "hip_2", p + "upper_leg", (0.0, 0.0, 0.0), (0, 0, s), "hip_yaw")
    body(m, p + "upper_leg", "upper_leg", (0.0, 0.0, -0.150), cyl_inertia(MASS["upper_leg"], 0.065, THIGH, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -THIGH / 2)), ("cylinder", 0.065, THIGH)))
    revolute(m, p + "knee", p + "upper_leg", p + "lower_leg", (0.0, 0.0, -THIGH), (0, -1, 0), "knee")
    body(m, p + "lower_leg", "lower_leg", (0.0, 0.0, -0.130), cyl_inertia(MASS["lower_leg"], 0.055, SHANK, "z"),
         (Tf.xyz_rpy((0.0, 0.0, -SHANK / 2)), ("cylinder", 0.055, SHANK)))
    revolute(m, p + "ankle_pitch", p + "lower_leg", p + "ankle_1", (0.0, 0.0, -SHANK), (0, 1, 0), "ankle_pitch")
    body(m, p + "ankle_1", "ankle_1", (0.0, 0.0, 0.0), cyl_inertia(MASS["ankle_1"], 0.04, 0.09, "y"),
         (Tf.xyz_rpy((0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)), ("cylinder", 0.04, 0.09)))
    revolute(m, p + "ankle_roll", p + "ankle_1", p + "ankle_2", (0.0, 0.0, 0.0), (s, 0, 0), "ankle_roll")
    body(m, p + "ankle_2", "ankle_2", (0.0, 0.0, -0.020), cyl_inertia(MASS["ankle_2"], 0.035, 0.08, "x"),
         (Tf.xyz_rpy((0.0, 0.0, -0.020), (0.0, math.pi / 2, 0.0)), ("cylinder", 0.035, 0.08)))
    m.add_joint(Joint(p + "foot_fixed_joint", "fixed", p + "ankle_2", p + "foot", Tf()))
    foot_h = 0.05
    cx = 0.5 * (FOOT_REAR_X + FOOT_FRONT_X)
    body(m, p + "foot", "foot", (cx, 0.0, -ANKLE_TO_SOLE + foot_h / 2),
         box_inertia(MASS["foot"], 0.22, 0.09, foot_h),
         (Tf.xyz_rpy((cx, 0.0, -ANKLE_TO_SOLE + foot_h / 2)), ("box", 0.22, 0.09, foot_h)))
    G.frame(m, p + "sole", p + "foot", (0.0, 0.0, -ANKLE_TO_SOLE))
    # The contact boxes: on fixed links in the sole plane, lifted 2 mm (bottom face at z = +0.002).
    lx, ly, lz = FOOT_BOX
    for part, x in (("front", FOOT_FRONT_X), ("rear", FOOT_REAR_X)):
        name = p + "foot_" + part
        link = m.add_link(Link(name, Inertial(MASS["foot_box"], Tf(), box_inertia(MASS["foot_box"], lx, ly, lz))))
        m.add_joint(Joint(name + "_fixed_joint", "fixed", p + "foot", name, Tf.xyz_rpy((x, 0.0, -ANKLE_TO_SOLE))))
        box = (Tf.xyz_rpy((0.0, 0.0, FOOT_BOX_LIFT + lz / 2)), ("box", lx, ly, lz))
        link.visuals.append(box)
        link.collisions.append(box)
        link.inertial.origin = Tf.xyz_rpy((0.0, 0.0, FOOT_BOX_LIFT + lz / 2))


HEADER = ("<!-- Generated by models/ergocub/generate_ergocub_urdf.py. Do not edit by hand.\n"
          "     ergoCub-class humanoid for telewalk (about 1.5 m, 56-57 kg). root_link (pelvis): x forward,\n"
          "     y left, z up. Units: m, kg, rad. Finger joint ranges exclude 0; the neck joints carry\n"
          "     placeholder effort / velocity limits. -->\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(HERE, "ergocub.urdf"), help="output path")
    args = ap.parse_args(argv)
    model = build()
    G.write_urdf(model, args.out, header=HEADER)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Generate telewalk's kestrel humanoid URDF (standard library only).

Usage:
  generate_kestrel_urdf.py                          -> writes models/kestrel/kestrel.urdf (no sole frames)
  generate_kestrel_urdf.py --out PATH               -> writes PATH
  generate_kestrel_urdf.py --with-sole-links PATH   -> writes PATH: the same robot plus fixed links
                                                       left_sole / right_sole at SOLE_OFFSET, the offsets
                                                       robot.toml declares (for the offset-frame test;
                                                       refused when robot.toml declares other offsets)

telewalk's third robot: small (1.3 m, 36 kg) and narrow-footed (feet 0.06 x 0.17 m), described the way
a public robot of another family is, so that nothing iCub-shaped can hide in code or in the walk configs:
  - its own naming: `pelvis`, `<side>_<joint>_joint` moving `<side>_<joint>_link`;
  - a 3-DoF waist (yaw, roll, pitch from the pelvis up), no neck: the head is welded to the torso;
  - every pitch axis is +y on both sides, so the hip flexes negative, the knee flexes positive and the
    ankle dorsiflexes negative; roll and yaw axes are +x / +z on both sides too (not mirrored), so the
    right side's roll and yaw limits are the left ones mirrored and a symmetric posture has opposite
    roll / yaw angles on the two sides;
  - no sole frames: each foot (the ankle roll link) carries four collision spheres whose bottoms lie
    SOLE_OFFSET[2] = 0.035 m below the ankle axes at the corners of the 0.17 x 0.06 m sole;
  - the waist joints carry placeholder limits (effort 1e9 N m, velocity 5e4 rad/s), as real URDFs do.
Model classes, inertia helpers and the URDF writer are the iCub generator's (../icub/generate_icub_urdf.py).
"""
import argparse
import math
import os
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ beside the shipped models
sys.path.insert(0, os.path.join(HERE, "..", "icub"))
import generate_icub_urdf as G  # noqa: E402  (the iCub generator's model classes and URDF writer)
Tf, Link, Joint, Inertial, Model = G.Tf, G.Link, G.Joint, G.Inertial, G.Model
box_inertia, cyl_inertia, sphere_inertia = G.box_inertia, G.cyl_inertia, G.sphere_inertia

ROBOT_NAME = "kestrel-1.3-telewalk"
SIDES = (("left", 1.0), ("right", -1.0))

# Proportions (m), pelvis frame at the zero posture.
HIP_Y = 0.065            # hip pitch axes 0.13 m apart: the feet are 0.13 m apart with straight legs
HIP_Z = -0.080
HIP_YAW_DZ = -0.040      # hip roll axis to hip yaw joint
THIGH = 0.280            # hip axes to knee axis
SHANK = 0.280            # knee axis to ankle axes
WAIST_ROLL_Z = 0.035     # waist yaw axis (at the pelvis origin) to the waist roll / pitch axes
SHOULDER_Y = 0.140
SHOULDER_Z = 0.300       # above the waist pitch axis
SHOULDER_YAW_DZ = -0.040
UPPER_ARM = 0.180        # shoulder to elbow
FOREARM = 0.150          # elbow to wrist pitch / yaw axes
WRIST_ROLL_DZ = -0.100   # elbow to the wrist roll joint, along the forearm
HEAD_Z = 0.400           # head link origin above the waist pitch axis (welded to the torso)
HEAD_RADIUS = 0.090
HEAD_CENTRE_Z = 0.100    # above the head link origin: the top of the head 1.30 m above the soles

# The sole: 0.17 x 0.06 m, its centre SOLE_OFFSET from the ankle roll link (x forward of the ankle axes,
# z below them). robot.toml declares left_sole / right_sole with exactly this offset.
SOLE_OFFSET = (0.020, 0.0, -0.035)
SOLE_LENGTH = 0.170
SOLE_WIDTH = 0.060
CONTACT_SPHERE_RADIUS = 0.005

MASS = {
    "pelvis": 4.50, "waist_yaw_link": 0.50, "waist_roll_link": 0.50, "torso_link": 8.00, "head_link": 1.50,
    # per arm 2.95
    "shoulder_pitch_link": 0.60, "shoulder_roll_link": 0.50, "shoulder_yaw_link": 0.70, "elbow_link": 0.60,
    "wrist_roll_link": 0.15, "wrist_pitch_link": 0.10, "wrist_yaw_link": 0.30,
    # per leg 7.50
    "hip_pitch_link": 1.20, "hip_roll_link": 1.00, "hip_yaw_link": 2.80, "knee_link": 1.80,
    "ankle_pitch_link": 0.15, "ankle_roll_link": 0.55,
}

# Per joint: (lower_deg, upper_deg, effort_Nm, velocity_rad_s), the left side; the right side's roll and
# yaw ranges are these mirrored (the axes are not). The waist: placeholders, as real URDFs carry them.
PLACEHOLDER = (1e9, 5e4)
LEFT_LIMITS = {
    "hip_pitch": (-150.0, 150.0, 90.0, 15.0), "hip_roll": (-25.0, 90.0, 90.0, 15.0),
    "hip_yaw": (-90.0, 90.0, 60.0, 15.0), "knee": (-3.0, 140.0, 120.0, 12.0),
    "ankle_pitch": (-50.0, 30.0, 60.0, 15.0), "ankle_roll": (-20.0, 20.0, 60.0, 15.0),
    "shoulder_pitch": (-170.0, 90.0, 35.0, 12.0), "shoulder_roll": (-10.0, 120.0, 35.0, 12.0),
    "shoulder_yaw": (-90.0, 90.0, 25.0, 12.0), "elbow": (-145.0, 0.0, 30.0, 12.0),
    "wrist_roll": (-90.0, 90.0, 20.0, 15.0), "wrist_pitch": (-60.0, 60.0, 20.0, 15.0),
    "wrist_yaw": (-60.0, 60.0, 20.0, 15.0),
}
MIRRORED = ("hip_roll", "hip_yaw", "ankle_roll", "shoulder_roll", "shoulder_yaw", "wrist_roll", "wrist_yaw")
WAIST_LIMITS = {"waist_yaw": (-150.0, 150.0) + PLACEHOLDER, "waist_roll": (-30.0, 30.0) + PLACEHOLDER,
                "waist_pitch": (-30.0, 45.0) + PLACEHOLDER}


def joint_limits():
    """URDF joint name -> (lower_deg, upper_deg, effort, velocity)."""
    out = {k + "_joint": v for k, v in WAIST_LIMITS.items()}
    for side, s in SIDES:
        for k, (lo, hi, eff, vel) in LEFT_LIMITS.items():
            if s < 0 and k in MIRRORED:
                lo, hi = -hi, -lo
            out["%s_%s_joint" % (side, k)] = (lo, hi, eff, vel)
    return out


LIMITS = joint_limits()
AX, AY, AZ = (1, 0, 0), (0, 1, 0), (0, 0, 1)


def body(model, name, mass_key, com, inertia, vis=None):
    return G.body(model, name, mass_key, com, inertia, vis, masses=MASS)


def revolute(model, name, parent, child, xyz, axis):
    G.revolute(model, name, parent, child, xyz, axis, name, limits=LIMITS)


def cylinder(m, name, key, com, r, length, axis):
    """A link whose mass sits in a cylinder of radius r along axis, centred at com."""
    rpy = {"x": (0.0, math.pi / 2, 0.0), "y": (math.pi / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}[axis]
    return body(m, name, key, com, cyl_inertia(MASS[key], r, length, axis),
                (Tf.xyz_rpy(com, rpy), ("cylinder", r, length)))


def build(with_sole_links=False):
    m = Model(ROBOT_NAME)
    pel = body(m, "pelvis", "pelvis", (0.0, 0.0, -0.030), box_inertia(MASS["pelvis"], 0.12, 0.20, 0.12))
    pel.visuals.append((Tf.xyz_rpy((0.0, 0.0, -0.030)), ("box", 0.12, 0.20, 0.12)))
    G.frame(m, "imu_in_pelvis", "pelvis", (-0.03, 0.0, -0.05))
    revolute(m, "waist_yaw_joint", "pelvis", "waist_yaw_link", (0.0, 0.0, 0.0), AZ)
    cylinder(m, "waist_yaw_link", "waist_yaw_link", (0.0, 0.0, 0.018), 0.045, 0.035, "z")
    revolute(m, "waist_roll_joint", "waist_yaw_link", "waist_roll_link", (0.0, 0.0, WAIST_ROLL_Z), AX)
    cylinder(m, "waist_roll_link", "waist_roll_link", (0.0, 0.0, 0.0), 0.035, 0.08, "x")
    revolute(m, "waist_pitch_joint", "waist_roll_link", "torso_link", (0.0, 0.0, 0.0), AY)
    torso = body(m, "torso_link", "torso_link", (-0.010, 0.0, 0.170), box_inertia(MASS["torso_link"], 0.15, 0.26, 0.30))
    torso.visuals.append((Tf.xyz_rpy((-0.010, 0.0, 0.170)), ("box", 0.15, 0.26, 0.30)))
    G.frame(m, "imu_in_torso", "torso_link", (-0.04, 0.0, 0.25))
    # The head: welded to the torso (no neck joints), a camera-like frame in front.
    m.add_joint(Joint("head_joint", "fixed", "torso_link", "head_link", Tf.xyz_rpy((0.0, 0.0, HEAD_Z))))
    body(m, "head_link", "head_link", (0.0, 0.0, HEAD_CENTRE_Z), sphere_inertia(MASS["head_link"], HEAD_RADIUS),
         (Tf.xyz_rpy((0.0, 0.0, HEAD_CENTRE_Z)), ("sphere", HEAD_RADIUS)))
    G.frame(m, "head_camera_link", "head_link", (0.080, 0.0, HEAD_CENTRE_Z))
    for side, s in SIDES:
        build_arm(m, side, s)
    for side, s in SIDES:
        build_leg(m, side, s, with_sole_links)
    return m


def build_arm(m, side, s):
    p = side + "_"
    revolute(m, p + "shoulder_pitch_joint", "torso_link", p + "shoulder_pitch_link", (0.0, s * SHOULDER_Y, SHOULDER_Z), AY)
    cylinder(m, p + "shoulder_pitch_link", "shoulder_pitch_link", (0.0, s * 0.015, 0.0), 0.040, 0.07, "y")
    revolute(m, p + "shoulder_roll_joint", p + "shoulder_pitch_link", p + "shoulder_roll_link", (0.0, 0.0, 0.0), AX)
    cylinder(m, p + "shoulder_roll_link", "shoulder_roll_link", (0.0, 0.0, -0.020), 0.035, 0.07, "x")
    revolute(m, p + "shoulder_yaw_joint", p + "shoulder_roll_link", p + "shoulder_yaw_link", (0.0, 0.0, SHOULDER_YAW_DZ), AZ)
    upper = UPPER_ARM + SHOULDER_YAW_DZ
    cylinder(m, p + "shoulder_yaw_link", "shoulder_yaw_link", (0.0, 0.0, -upper / 2), 0.035, upper, "z")
    revolute(m, p + "elbow_joint", p + "shoulder_yaw_link", p + "elbow_link", (0.0, 0.0, -upper), AY)
    cylinder(m, p + "elbow_link", "elbow_link", (0.0, 0.0, WRIST_ROLL_DZ / 2), 0.030, -WRIST_ROLL_DZ, "z")
    revolute(m, p + "wrist_roll_joint", p + "elbow_link", p + "wrist_roll_link", (0.0, 0.0, WRIST_ROLL_DZ), AZ)
    rest = FOREARM + WRIST_ROLL_DZ
    cylinder(m, p + "wrist_roll_link", "wrist_roll_link", (0.0, 0.0, -rest / 2), 0.025, rest, "z")
    revolute(m, p + "wrist_pitch_joint", p + "wrist_roll_link", p + "wrist_pitch_link", (0.0, 0.0, -rest), AY)
    body(m, p + "wrist_pitch_link", "wrist_pitch_link", (0.0, 0.0, 0.0), sphere_inertia(MASS["wrist_pitch_link"], 0.02),
         (Tf(), ("sphere", 0.02)))
    revolute(m, p + "wrist_yaw_joint", p + "wrist_pitch_link", p + "wrist_yaw_link", (0.0, 0.0, 0.0), AX)
    body(m, p + "wrist_yaw_link", "wrist_yaw_link", (0.0, 0.0, -0.045), box_inertia(MASS["wrist_yaw_link"], 0.07, 0.03, 0.09),
         (Tf.xyz_rpy((0.0, 0.0, -0.045)), ("box", 0.07, 0.03, 0.09)))
    # palm centre on the palm surface (facing the body with the arm hanging)
    G.frame(m, p + "palm_link", p + "wrist_yaw_link", (0.0, -s * 0.015, -0.050))


def build_leg(m, side, s, with_sole_links):
    p = side + "_"
    revolute(m, p + "hip_pitch_joint", "pelvis", p + "hip_pitch_link", (0.0, s * HIP_Y, HIP_Z), AY)
    cylinder(m, p + "hip_pitch_link", "hip_pitch_link", (0.0, s * 0.010, 0.0), 0.050, 0.07, "y")
    revolute(m, p + "hip_roll_joint", p + "hip_pitch_link", p + "hip_roll_link", (0.0, 0.0, 0.0), AX)
    cylinder(m, p + "hip_roll_link", "hip_roll_link", (0.0, 0.0, HIP_YAW_DZ / 2), 0.045, 0.08, "x")
    revolute(m, p + "hip_yaw_joint", p + "hip_roll_link", p + "hip_yaw_link", (0.0, 0.0, HIP_YAW_DZ), AZ)
    thigh = THIGH + HIP_YAW_DZ
    cylinder(m, p + "hip_yaw_link", "hip_yaw_link", (0.0, 0.0, -0.45 * thigh), 0.055, thigh, "z")
    revolute(m, p + "knee_joint", p + "hip_yaw_link", p + "knee_link", (0.0, 0.0, -thigh), AY)
    cylinder(m, p + "knee_link", "knee_link", (0.0, 0.0, -0.40 * SHANK), 0.045, SHANK, "z")
    revolute(m, p + "ankle_pitch_joint", p + "knee_link", p + "ankle_pitch_link", (0.0, 0.0, -SHANK), AY)
    cylinder(m, p + "ankle_pitch_link", "ankle_pitch_link", (0.0, 0.0, 0.0), 0.020, 0.05, "y")
    revolute(m, p + "ankle_roll_joint", p + "ankle_pitch_link", p + "ankle_roll_link", (0.0, 0.0, 0.0), AX)
    # The foot is the ankle roll link: a plate above the sole and four contact spheres whose bottoms
    # touch the sole plane at its corners. No sole frame (another family's URDF has none).
    sx, sy, sz = SOLE_OFFSET
    plate_h = 0.025
    plate_com = (sx, sy, sz + plate_h / 2 + 2 * CONTACT_SPHERE_RADIUS)
    foot = body(m, p + "ankle_roll_link", "ankle_roll_link", plate_com,
                box_inertia(MASS["ankle_roll_link"], SOLE_LENGTH, SOLE_WIDTH, plate_h),
                (Tf.xyz_rpy(plate_com), ("box", SOLE_LENGTH, SOLE_WIDTH, plate_h)))
    r = CONTACT_SPHERE_RADIUS
    for cx in (sx - SOLE_LENGTH / 2 + r, sx + SOLE_LENGTH / 2 - r):
        for cy in (sy - SOLE_WIDTH / 2 + r, sy + SOLE_WIDTH / 2 - r):
            foot.collisions.append((Tf.xyz_rpy((cx, cy, sz + r)), ("sphere", r)))
    if with_sole_links:
        G.frame(m, p + "sole", p + "ankle_roll_link", SOLE_OFFSET, jname=p + "sole_joint")


HEADER = ("<!-- Generated by models/kestrel/generate_kestrel_urdf.py%s. Do not edit by hand.\n"
          "     kestrel humanoid for telewalk (1.3 m, 36 kg, feet 0.17 x 0.06 m). pelvis: x forward,\n"
          "     y left, z up. Units: m, kg, rad. The waist joints carry placeholder effort / velocity\n"
          "     limits. %s -->\n")
NO_SOLES = "No sole frames: each foot carries four contact spheres."
SOLE_LINKS = ("Test variant: fixed links left_sole / right_sole added at the\n"
              "     sole offset that robot.toml declares.")


def check_declared_soles(robot_toml=os.path.join(HERE, "robot.toml")):
    """The sole links of --with-sole-links stand for the offsets robot.toml declares: refuse to write them when the
    two disagree (the offset-frame test would then compare two different robots)."""
    with open(robot_toml, "rb") as f:
        frames = tomllib.load(f)["frames"]
    for side, _ in SIDES:
        sole = frames[side + "_sole"]
        want = {"link": side + "_ankle_roll_link", "xyz": list(SOLE_OFFSET), "rpy": [0.0, 0.0, 0.0]}
        got = {"rpy": [0.0, 0.0, 0.0], **sole} if isinstance(sole, dict) else None  # rpy may be left out
        if got != want:
            raise SystemExit("%s: [frames] %s_sole is %r, the generator's sole links are %r" % (robot_toml, side, sole, want))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(HERE, "kestrel.urdf"), help="output path")
    ap.add_argument("--with-sole-links", metavar="PATH", default=None,
                    help="write, to PATH instead, the model with fixed links left_sole / right_sole at the sole offset")
    args = ap.parse_args(argv)
    with_soles = args.with_sole_links is not None
    if with_soles:
        check_declared_soles()
    out = args.with_sole_links if with_soles else args.out
    model = build(with_soles)
    header = HEADER % ((" --with-sole-links", SOLE_LINKS) if with_soles else ("", NO_SOLES))
    G.write_urdf(model, out, header=header)
    return 0


if __name__ == "__main__":
    sys.exit(main())

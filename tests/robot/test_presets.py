"""The shipped robot presets load, are consistent, and match their published figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.robot import load_robot, preset_names

PRESETS = ("nao-thesis", "nao", "nao-simspark")

LEG_ORDER = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")

# The published figures each preset must reproduce (derived from its kinematic tree).
FIGURES = {
    # thesis Table 3-3
    "nao-thesis": {
        "thigh": 0.14, "shank": 0.11, "hip_width": 0.10, "ankle_height": 0.02,
        "hip_offset": (0.0, 0.05, 0.0), "mass": 4.346, "sole": (0.16, 0.08),
    },
    # Aldebaran H25 links (HipOffsetY/Z, ThighLength, TibiaLength, FootHeight); ros-naoqi naoV50 URDF masses
    "nao": {
        "thigh": 0.100, "shank": 0.1029, "hip_width": 0.100, "ankle_height": 0.04519,
        "hip_offset": (0.0, 0.05, -0.085), "mass": 5.30535, "sole": (0.150, 0.0888),
    },
    # robots.md rcssserver3d table: hip (±0.055, −0.01, −0.115), knee (…, −0.005, −0.235), ankle (…, −0.005, −0.335)
    "nao-simspark": {
        "thigh": math.hypot(0.120, 0.005), "shank": 0.100, "hip_width": 0.110, "ankle_height": 0.05,
        "hip_offset": (-0.01, 0.055, -0.115), "mass": 4.607, "sole": (0.16, 0.08),
    },
}

# Joints whose right range is knowingly not the mirror of the left one. The thesis' Table 5-1
# gives RHipYawPitch the negated LHipYawPitch range although the axis is already mirrored
# (one motor drives both on the real Nao, so the ranges should be equal).
RANGE_MIRROR_EXCEPTIONS = {"nao-thesis": {"HipYawPitch"}}

# robots.md, 'Nao in rcssserver3d / SimSpark': server joint ranges in degrees, per side.
SIMSPARK_DEGREES = {
    "HeadYaw": ("he1", "hj1", (-120, 120)),
    "HeadPitch": ("he2", "hj2", (-45, 45)),
    "LShoulderPitch": ("lae1", "laj1", (-120, 120)),
    "RShoulderPitch": ("rae1", "raj1", (-120, 120)),
    "LShoulderRoll": ("lae2", "laj2", (-1, 95)),
    "RShoulderRoll": ("rae2", "raj2", (-95, 1)),
    "LElbowYaw": ("lae3", "laj3", (-120, 120)),
    "RElbowYaw": ("rae3", "raj3", (-120, 120)),
    "LElbowRoll": ("lae4", "laj4", (-90, 1)),
    "RElbowRoll": ("rae4", "raj4", (-1, 90)),
}
SIMSPARK_LEG_DEGREES = {  # (left, right)
    "HipYawPitch": ((-90, 1), (-90, 1)),
    "HipRoll": ((-25, 45), (-45, 25)),
    "HipPitch": ((-25, 100), (-25, 100)),
    "KneePitch": ((-130, 1), (-130, 1)),
    "AnklePitch": ((-45, 75), (-45, 75)),
    "AnkleRoll": ((-45, 25), (-25, 45)),
}
# robots.md server axes, SimSpark frame (x right, y forward, z up); f = +1 right side, -1 left side.
SIMSPARK_AXES = {
    "HeadYaw": lambda f: (0, 0, 1),
    "HeadPitch": lambda f: (1, 0, 0),
    "ShoulderPitch": lambda f: (1, 0, 0),
    "ShoulderRoll": lambda f: (0, 0, 1),
    "ElbowYaw": lambda f: (0, 1, 0),
    "ElbowRoll": lambda f: (0, 0, 1),
    "HipYawPitch": lambda f: (-math.sqrt(0.5), 0, f * math.sqrt(0.5)),
    "HipRoll": lambda f: (0, 1, 0),
    "HipPitch": lambda f: (1, 0, 0),
    "KneePitch": lambda f: (1, 0, 0),
    "AnklePitch": lambda f: (1, 0, 0),
    "AnkleRoll": lambda f: (0, 1, 0),
}

# The real Nao's leg ranges (rad, robots.md / ros-naoqi URDF), left side; right = mirror for roll joints.
NAO_LEFT_LEG_RANGES = {
    "HipYawPitch": (-1.1453, 0.7407),
    "HipRoll": (-0.3794, 0.7905),
    "HipPitch": (-1.5359, 0.4840),
    "KneePitch": (-0.0923, 2.1126),
    "AnklePitch": (-1.1894, 0.9226),
    "AnkleRoll": (-0.3978, 0.7690),
}


def mirror_point(p):
    return np.array([p[0], -p[1], p[2]])


def mirror_axis(a):
    """The axis of the mirror-image rotation (an axis is a pseudo-vector: reflecting y flips x and z)."""
    return np.array([-a[0], a[1], -a[2]])


def ss_to_ours(v):
    """SimSpark (x right, y forward, z up) to ours (x forward, y left, z up)."""
    return np.array([v[1], -v[0], v[2]])


@pytest.fixture(params=PRESETS)
def preset(request):
    return request.param


def test_presets_are_shipped():
    assert set(PRESETS) <= set(preset_names())


def test_loads(preset):
    robot = load_robot(preset)
    assert robot.name == preset
    assert robot.root in {link.name for link in robot.links}


def test_twelve_leg_joints_in_aldebaran_order(preset):
    robot = load_robot(preset)
    assert robot.legs["left"] == tuple("L" + n for n in LEG_ORDER)
    assert robot.legs["right"] == tuple("R" + n for n in LEG_ORDER)
    assert len(set(robot.leg_joint_names)) == 12
    # each chain is a chain: every joint's child link is the next joint's parent link
    for side in ("left", "right"):
        chain = [robot.joint(n) for n in robot.legs[side]]
        assert chain[0].parent == robot.root
        for upper, lower in zip(chain, chain[1:]):
            assert upper.child == lower.parent


def test_right_leg_mirrors_left(preset):
    robot = load_robot(preset)
    for suffix in LEG_ORDER:
        left, right = robot.joint("L" + suffix), robot.joint("R" + suffix)
        np.testing.assert_allclose(robot.joint_anchor(right.name), mirror_point(robot.joint_anchor(left.name)),
                                   atol=1e-9)
        # the right axis is the mirror axis (same angle = mirror motion) or its negative (negated angle)
        mirrored = mirror_axis(left.axis)
        same = np.allclose(right.axis, mirrored, atol=1e-9)
        negated = np.allclose(right.axis, -mirrored, atol=1e-9)
        assert same or negated, f"{preset}: {right.name} axis {right.axis} does not mirror {left.axis}"
        if suffix not in RANGE_MIRROR_EXCEPTIONS.get(preset, set()):
            expect = left.range if same else (-left.range[1], -left.range[0])
            np.testing.assert_allclose(right.range, expect, atol=0.02, err_msg=f"{preset}: {right.name} range")
        # the links the joints carry mirror too
        lchild, rchild = robot.link(left.child), robot.link(right.child)
        assert rchild.mass == pytest.approx(lchild.mass)
        np.testing.assert_allclose(rchild.com, mirror_point(lchild.com), atol=1e-9)


def test_arms_mirror(preset):
    robot = load_robot(preset)
    for joint in robot.joints:
        if joint.name.startswith("L") and joint.name not in robot.legs["left"]:
            other = robot.joint("R" + joint.name[1:])
            np.testing.assert_allclose(robot.joint_anchor(other.name), mirror_point(robot.joint_anchor(joint.name)),
                                       atol=1e-9)
            assert robot.link(other.child).mass == pytest.approx(robot.link(joint.child).mass)


def test_derived_geometry_matches_published_figures(preset):
    robot = load_robot(preset)
    expect = FIGURES[preset]
    geometry = robot.leg_geometry()
    assert geometry.thigh == pytest.approx(expect["thigh"], abs=1e-6)
    assert geometry.shank == pytest.approx(expect["shank"], abs=1e-6)
    assert geometry.hip_width == pytest.approx(expect["hip_width"], abs=1e-6)
    assert geometry.ankle_height == pytest.approx(expect["ankle_height"], abs=1e-6)
    np.testing.assert_allclose(geometry.hip_offset, expect["hip_offset"], atol=1e-9)
    length, width = expect["sole"]
    assert geometry.foot.length == pytest.approx(length, abs=2e-3)
    assert geometry.foot.width == pytest.approx(width, abs=1e-3)
    assert geometry.foot.heel + geometry.foot.toe == pytest.approx(geometry.foot.length)


def test_nao_figures():
    robot = load_robot("nao")
    hip = robot.joint_anchor("LHipPitch")
    knee = robot.joint_anchor("LKneePitch")
    ankle = robot.joint_anchor("LAnklePitch")
    np.testing.assert_allclose(knee - hip, [0, 0, -0.100], atol=1e-12)
    np.testing.assert_allclose(ankle - knee, [0, 0, -0.1029], atol=1e-12)
    np.testing.assert_allclose(robot.joint("LHipYawPitch").axis, [0, 0.7071068, -0.7071068], atol=1e-6)
    np.testing.assert_allclose(robot.joint("RHipYawPitch").axis, [0, 0.7071068, 0.7071068], atol=1e-6)
    np.testing.assert_allclose(robot.joint_anchor("HeadYaw"), [0, 0, 0.1265], atol=1e-12)
    np.testing.assert_allclose(robot.joint_anchor("LShoulderPitch"), [0, 0.098, 0.100], atol=1e-12)
    np.testing.assert_allclose(robot.joint_anchor("LWristYaw"), [0.105 + 0.05595, 0.098 + 0.015, 0.100], atol=1e-12)
    for suffix, (low, high) in NAO_LEFT_LEG_RANGES.items():
        left, right = robot.joint("L" + suffix), robot.joint("R" + suffix)
        np.testing.assert_allclose(left.range, (low, high), atol=1e-4)
        pitch = suffix in ("HipPitch", "KneePitch", "AnklePitch")  # reduction B
        assert left.max_speed == pytest.approx(6.40 if pitch else 4.16)
        assert left.max_torque == pytest.approx(3.02 if pitch else 3.35)
        assert (right.max_speed, right.max_torque) == (left.max_speed, left.max_torque)
    # the sole is not centred under the ankle: it reaches further forward and outward
    foot = robot.foot
    assert foot.toe > foot.heel
    assert foot.lateral_offset > 0


def test_simspark_figures():
    robot = load_robot("nao-simspark")
    hip = robot.joint_anchor("LHipPitch")
    knee = robot.joint_anchor("LKneePitch")
    ankle = robot.joint_anchor("LAnklePitch")
    roll = robot.joint_anchor("LAnkleRoll")
    # the knee and ankle sit 5 mm forward of the hip, the ankle roll axis 5 mm below the pitch axis
    np.testing.assert_allclose(knee - hip, [0.005, 0, -0.120], atol=1e-12)
    np.testing.assert_allclose(ankle - knee, [0, 0, -0.100], atol=1e-12)
    np.testing.assert_allclose(roll - ankle, [0, 0, -0.005], atol=1e-12)
    # torso centre to sole 0.385; foot box 0.16 long, 0.05 behind and 0.11 ahead of the ankle
    assert ankle[2] - robot.foot.ankle_height == pytest.approx(-0.385)
    assert (robot.foot.heel, robot.foot.toe, robot.foot.lateral_offset) == pytest.approx((0.05, 0.11, 0.0))
    for joint in robot.joints:
        assert joint.max_speed == pytest.approx(6.1395)
        assert joint.max_torque == pytest.approx(10.0)


def test_total_mass(preset):
    assert load_robot(preset).total_mass == pytest.approx(FIGURES[preset]["mass"], abs=5e-4)


def test_every_joint_has_an_ordered_range_and_limits(preset):
    robot = load_robot(preset)
    for joint in robot.joints:
        low, high = joint.range
        assert low < high, joint.name
        assert -math.pi <= low and high <= math.pi, joint.name
        assert joint.max_speed > 0 and joint.max_torque > 0, joint.name
        assert abs(np.linalg.norm(joint.axis) - 1) < 1e-9, joint.name


def test_link_inertias_are_physical(preset):
    robot = load_robot(preset)
    for link in robot.links:
        ixx, iyy, izz = link.inertia[:3]
        assert min(ixx, iyy, izz) >= 0, link.name
        if link.mass > 0 and preset != "nao-thesis":  # the thesis' rods have no axial inertia
            # triangle inequality of principal moments (loose, off-diagonal terms are small)
            assert ixx + iyy >= izz * 0.99 and iyy + izz >= ixx * 0.99 and ixx + izz >= iyy * 0.99, link.name


@pytest.mark.parametrize(
    "topic",
    ["links.*.mass", "links.*.com", "links.*.inertia", "joints.*.origin", "joints.*.axis",
     "joints.*.range", "joints.*.max_speed", "joints.*.max_torque", "foot"],
)
def test_every_number_has_a_source(preset, topic):
    sources = load_robot(preset).sources
    assert sources, f"{preset} records no sources"
    assert topic in sources, f"{preset}: no source for {topic}"
    assert len(sources[topic].strip()) > 20


def test_simspark_servers_cover_the_legs():
    robot = load_robot("nao-simspark")
    server = robot.servers["rcssserver3d"]
    assert server.robot_type == "0"
    for side in ("left", "right"):
        prefix = side[0]
        for i, name in enumerate(robot.legs[side], start=1):
            mapping = server.joints[name]
            assert mapping.effector == f"{prefix}le{i}"
            assert mapping.perceptor == f"{prefix}lj{i}"
            assert mapping.sign in (1.0, -1.0) and mapping.offset == 0.0


def _server_degrees(joint, mapping):
    ends = sorted(mapping.sign * q + mapping.offset for q in joint.range)
    return tuple(math.degrees(e) for e in ends)


def test_simspark_server_ranges_map_back_to_the_table():
    robot = load_robot("nao-simspark")
    server = robot.servers["rcssserver3d"]
    expected = dict(SIMSPARK_DEGREES)
    for suffix, (left, right) in SIMSPARK_LEG_DEGREES.items():
        i = LEG_ORDER.index(suffix) + 1
        expected["L" + suffix] = (f"lle{i}", f"llj{i}", left)
        expected["R" + suffix] = (f"rle{i}", f"rlj{i}", right)
    assert set(server.joints) == set(expected) == {j.name for j in robot.joints}
    for name, (effector, perceptor, degrees) in expected.items():
        mapping = server.joints[name]
        assert (mapping.effector, mapping.perceptor) == (effector, perceptor)
        np.testing.assert_allclose(_server_degrees(robot.joint(name), mapping), degrees, atol=1e-3, err_msg=name)


def test_simspark_axes_are_the_servers_axes_up_to_the_sign():
    """sign * our axis is the server's axis converted to our frame (the server turns by sign * q about it)."""
    robot = load_robot("nao-simspark")
    server = robot.servers["rcssserver3d"]
    for joint in robot.joints:
        side = 1 if joint.name.startswith("R") else -1
        base = joint.name[1:] if joint.name[0] in "LR" else joint.name
        expect = ss_to_ours(SIMSPARK_AXES[base](side))
        np.testing.assert_allclose(server.joints[joint.name].sign * np.asarray(joint.axis), expect, atol=1e-9,
                                   err_msg=joint.name)


def test_simspark_signs_follow_the_real_nao():
    """Positive angles mean what they mean on the Nao: the same axis as the `nao` preset's joint."""
    sim, real = load_robot("nao-simspark"), load_robot("nao")
    for joint in sim.joints:
        np.testing.assert_allclose(joint.axis, real.joint(joint.name).axis, atol=1e-6, err_msg=joint.name)
    # and the big ranges point the same way: knee bends positive, hip flexes negative, ankle dorsiflexes negative
    for name in ("LKneePitch", "LHipPitch", "LAnklePitch", "LHipRoll", "LShoulderRoll", "LElbowRoll"):
        sim_low, sim_high = sim.joint(name).range
        real_low, real_high = real.joint(name).range
        assert (abs(sim_high) > abs(sim_low)) == (abs(real_high) > abs(real_low)), name


def rotate(axis, angle, vector):
    """Rodrigues: ``vector`` turned by ``angle`` about the unit ``axis``."""
    a, v = np.asarray(axis, dtype=float), np.asarray(vector, dtype=float)
    return v * math.cos(angle) + np.cross(a, v) * math.sin(angle) + a * np.dot(a, v) * (1 - math.cos(angle))


def test_positive_angles_follow_the_nao_conventions(preset):
    """Aldebaran's signs: +HipPitch swings the leg back, +KneePitch bends the knee, +AnklePitch puts the
    toe down, +HipRoll / +AnkleRoll turn about +x (the leg swings left), +HipYawPitch pitches the leg back."""
    robot = load_robot(preset)
    down, forward = (0, 0, -1), (1, 0, 0)
    for side in "LR":
        assert rotate(robot.joint(side + "HipPitch").axis, 0.3, down)[0] < 0
        assert rotate(robot.joint(side + "KneePitch").axis, 0.3, down)[0] < 0
        assert rotate(robot.joint(side + "AnklePitch").axis, 0.3, forward)[2] < 0
        assert rotate(robot.joint(side + "HipRoll").axis, 0.3, down)[1] > 0
        assert rotate(robot.joint(side + "AnkleRoll").axis, 0.3, down)[1] > 0
        assert rotate(robot.joint(side + "HipYawPitch").axis, 0.3, down)[0] < 0
    if preset != "nao-thesis":
        assert rotate(robot.joint("HeadPitch").axis, 0.3, forward)[2] < 0  # look down
        assert rotate(robot.joint("HeadYaw").axis, 0.3, forward)[1] > 0  # look left
        for side in "LR":
            assert rotate(robot.joint(side + "ShoulderPitch").axis, 0.3, forward)[2] < 0  # arm down
        assert rotate(robot.joint("LShoulderRoll").axis, 0.3, forward)[1] > 0  # left arm outward

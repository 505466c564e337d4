"""The creature zoo of the seed paper (Fig. 2 and Table 4) as `Design`s.

Daisy6/4/3 follow HEBI's Daisy HRDF [S]. Dog and the bipeds are estimates [E]; every estimate is
listed with its reason in xml/README.md. Angles in rad; mirrored (right) limbs negate the left
limb's angles (HEBI's convention: left knees bend negative on Daisy).
"""

from __future__ import annotations

import math

from hebijax.creatures import parts
from hebijax.creatures.design import (
    Act,
    Adapter,
    Bracket,
    Design,
    Foot,
    Joint,
    Limb,
    Tube,
    mirror_joint,
)

DAISY_LINK = 0.325  # [S: daisyLeg-*.hrdf]
DAISY_CORNER_R = 0.2375  # [S: Daisy.hrdf]
DAISY_MIDDLE_R = 0.1875  # [S: Daisy.hrdf]
# Daisy legs in HRDF order 1..6: (name, yaw of the mount, radius, side) [S: Daisy.hrdf].
DAISY_LEGS = (
    ("lf", math.pi / 6, DAISY_CORNER_R, "left"),
    ("rf", -math.pi / 6, DAISY_CORNER_R, "right"),
    ("lm", math.pi / 2, DAISY_MIDDLE_R, "left"),
    ("rm", -math.pi / 2, DAISY_MIDDLE_R, "right"),
    ("lb", 5 * math.pi / 6, DAISY_CORNER_R, "left"),
    ("rb", -5 * math.pi / 6, DAISY_CORNER_R, "right"),
)


def _side(joints: list[Joint], side: str, prefix: str) -> list[Joint]:
    named = [Joint(f"{prefix}_{j.name}", *_fields(j)) for j in joints]
    if side == "left":
        return named
    return [mirror_joint(j, j.name) for j in named]


def _fields(j: Joint) -> tuple:
    return (j.model, j.default, j.low, j.high, j.d_low, j.d_high)


# Daisy left-leg joints. Default pose = HEBI's stance IK seed (−0.3, −1.9) for shoulder/elbow
# [S: CPPEX leg.cpp] with the base yaw at 0 [E]; ranges [E: HEBI.md §5]; action bounds [E].
_DAISY_LEFT = [
    Joint("base", "X8-9", 0.0, -0.8, 0.8, -0.4, 0.4),
    Joint("shoulder", "X8-16", -0.3, -1.6, 1.6, -0.6, 0.6),
    Joint("elbow", "X8-9", -1.9, -2.6, 0.5, -0.6, 0.6),
]


def daisy_leg(name: str, yaw: float, radius: float, side: str) -> Limb:
    base, shoulder, elbow = _side(_DAISY_LEFT, side, name)
    bracket = "X5HeavyLeftInside" if side == "left" else "X5HeavyRightInside"
    c, s = math.cos(yaw), math.sin(yaw)
    elements = (
        Act(base),
        Bracket(bracket),
        Act(shoulder),
        Tube(DAISY_LINK, math.pi),
        Act(elbow),
        Tube(DAISY_LINK, 0.0, end=True, collide=True),
        Foot("sphere"),
    )
    return Limb(name, (radius * c, radius * s, 0.0), (0.0, 0.0, 1.0), (c, s, 0.0), elements)


def daisy(name: str, keep: tuple[str, ...]) -> Design:
    legs = tuple(daisy_leg(*leg) for leg in DAISY_LEGS if leg[0] in keep)
    return Design(name, parts.DAISY_CHASSIS, legs)


# Dog [E]: the Daisy corner legs with J1 turned to an ab/adduction axis along body x, so the legs
# hang under the body; thigh 0.30 m, shank 0.325 m; feet under the hips. As in a mammal, the
# front knees (elbows) point backward and the hind knees forward; the legs splay outward by
# 0.25 rad; the default pose is a crouch. Each is needed under the kit gains (docs/results/
# README.md, "The Dog's stance"): with every knee backward the knees' sag under load carries
# the torso backward until the Dog sits on its hind shins; with vertical legs the four soft
# ab/adduction loops (4 x 15 N·m/rad) are weaker than gravity's sideways tipping moment
# (m·g·h ~ 63 N·m/rad at the old 0.43 m) and it rolls over.
DOG_THIGH = 0.30
DOG_HIP_X = 0.206  # hip-pitch axes at x = ±0.206 m, the Daisy corner mounts' x [D]
DOG_HIP_Y = DAISY_CORNER_R * 0.5  # 0.119 m [D]
DOG_SPLAY = 0.25  # rad, ab/adduction default: feet at y = ±0.26 m [E]
# Default hip pitch (rad; knee = 2 x hip keeps the foot under the hip) [E]: a crouch with the
# torso at ~0.23 m. The untrained policy's exploration noise tipped the Dog over within 20 s in
# 6-8 of 8 lanes at hip 0.7-0.85 (torso ~0.40-0.32 m), 5 of 8 at 0.9, none at 0.95
# (`benchmarks/fall_probe.py`); at 1.0 the knees, loaded near their continuous torque, sag and
# heat until one side gives way after ~16 s at zero action.
DOG_HIP = 0.95
# Knee action range (rad around the crouch) [E]: 0.2 toward straight, 0.6 toward folded. Under
# slow random moves (`benchmarks/fall_probe.py --hold 1`, 16 lanes x 10 s, noise std 0.65 / 1.0)
# the Dog fell in 0.75 / 0.94 of the lanes with ±0.6 knees, 0.25 / 0.56 with ±0.3, 0.00 / 0.12
# with ±0.2 and with 0.2 straight / 0.6 folded, 0.69 / 0.75 with 0.4 straight / 0.2 folded
# (Daisy4: 0.19 / 0.12): straightening a crouched knee lifts its corner and tips the Dog;
# folding one lowers it. The fold is what lifts a foot: the best held, upright lift of foot 1
# found (`benchmarks/lift_probe.py --search 1`, |roll|, |pitch| <= 0.4 rad) was 4.1 cm with
# ±0.2 knees and 21.9 cm with this range (session 7, docs/results/README.md, Finding 8). Hips
# keep ±0.6 (the stride).
DOG_KNEE_STRAIGHTEN, DOG_KNEE_FOLD = 0.2, 0.6
_DOG_FRONT_LEFT = [
    Joint("abduct", "X8-9", DOG_SPLAY, -0.6, 0.6, -0.3, 0.3),
    Joint("hip", "X8-16", DOG_HIP, -1.6, 1.6, -0.6, 0.6),
    Joint("knee", "X8-9", 2 * DOG_HIP, -0.5, 2.6, -DOG_KNEE_STRAIGHTEN, DOG_KNEE_FOLD),
]
# Hind legs: hip and knee mirrored about the vertical (knee forward, foot under the hip).
_DOG_HIND_LEFT = [
    _DOG_FRONT_LEFT[0],
    Joint("hip", "X8-16", -DOG_HIP, -1.6, 1.6, -0.6, 0.6),
    Joint("knee", "X8-9", -2 * DOG_HIP, -2.6, 0.5, -DOG_KNEE_FOLD, DOG_KNEE_STRAIGHTEN),
]


def dog_leg(name: str, front: bool, side: str) -> Limb:
    abduct, hip, knee = _side(_DOG_FRONT_LEFT if front else _DOG_HIND_LEFT, side, name)
    sy = 1.0 if side == "left" else -1.0
    # J1 output (0.045) + heavy bracket (0.055) lie along +x before the hip-pitch axis [S: HD].
    x = (DOG_HIP_X if front else -DOG_HIP_X) - 0.1
    bracket = "X5HeavyLeftOutside" if side == "left" else "X5HeavyRightOutside"
    elements = (
        Act(abduct),
        Bracket(bracket),
        Act(hip),
        Tube(DOG_THIGH, math.pi),
        Act(knee),
        Tube(DAISY_LINK, 0.0, end=True, collide=True),
        Foot("sphere"),
    )
    return Limb(name, (x, sy * DOG_HIP_Y, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0), elements)


def dog() -> Design:
    legs = (
        dog_leg("lf", True, "left"),
        dog_leg("rf", True, "right"),
        dog_leg("lb", False, "left"),
        dog_leg("rb", False, "right"),
    )
    return Design("dog", parts.DAISY_CHASSIS, legs)


# Bipeds [E]: no public geometry of HEBI's Florence exists (HEBI.md §6). Per leg: hip yaw (X8-9,
# axis −z) → heavy bracket → hip roll (X8-16, axis x) → heavy bracket → hip pitch (X8-16, axis y)
# → thigh tube → knee (X8-16) → shank tube → ankle pitch (X8-9) → light bracket → ankle roll
# (X8-9) → foot. Each housing's 0.045 m output offset is taken back by the next adapter so the
# pitch axes stay in one plane.
HIP_Y = 0.10  # hip spacing ±0.10 m [E: HEBI.md §6.2]
HEAVY = parts.BRACKETS["X5HeavyLeftInside"].mass  # 0.215 kg [S]
LIGHT = parts.BRACKETS["X5LightLeft"].mass  # 0.100 kg [S]
_UP, _DOWN, _FWD = (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0)


def _biped_left(knee_low: float, knee_high: float, pose: tuple[float, float, float]) -> list[Joint]:
    hip, knee, ankle = pose
    return [
        Joint("hip_yaw", "X8-9", 0.0, -0.6, 0.6, -0.3, 0.3),
        Joint("hip_roll", "X8-16", 0.0, -0.5, 0.5, -0.3, 0.3),
        Joint("hip_pitch", "X8-16", hip, -1.6, 1.6, -0.8, 0.8),
        Joint("knee", "X8-16", knee, knee_low, knee_high, -0.8, 0.8),
        Joint("ankle_pitch", "X8-9", ankle, -1.0, 1.0, -0.5, 0.5),
        Joint("ankle_roll", "X8-9", 0.0, -0.5, 0.5, -0.3, 0.3),
    ]


def biped_leg(name: str, side: str, left: list[Joint], lengths: tuple[float, float], foot: str):
    yaw, roll, pitch, knee, ankle_p, ankle_r = _side(left, side, name)
    s = 1.0 if side == "left" else -1.0
    lat = (0.0, s, 0.0)
    thigh, shank = lengths
    elements = (
        Act(yaw),
        Adapter("bracket", (0.0, 0.0, -0.055), _FWD, _UP, HEAVY),
        Act(roll),
        Adapter("bracket", (-0.045, 0.0, -0.055), lat, _DOWN, HEAVY),
        Act(pitch),
        Adapter("tube", (0.0, -s * 0.045, -thigh), lat, _DOWN, parts.tube_mass(thigh), True, 0.016),
        Act(knee),
        Adapter("tube", (0.0, -s * 0.045, -shank), lat, _DOWN, parts.tube_mass(shank), True, 0.016),
        Act(ankle_p),
        Adapter("bracket", (0.0, -s * 0.045, -0.05), _FWD, _UP, LIGHT),
        Act(ankle_r),
        Foot(foot, (-0.025, 0.0, -0.035)),
    )
    return Limb(name, (0.0, s * HIP_Y, 0.0), _DOWN, _FWD, elements)


# Florence [E]: long 0.40 m segments; knee flexed backward at start (thigh back, shank forward).
FLORENCE_LEFT = _biped_left(-2.2, 0.3, (0.4, -0.8, 0.4))
FLORENCE_LENGTHS = (0.40, 0.40)
# Flori [E]: human-like legs, 0.325 m Daisy tubes, knee flexed forward, nearly straight.
FLORI_LEFT = _biped_left(-0.3, 2.2, (-0.25, 0.5, -0.25))
FLORI_LENGTHS = (DAISY_LINK, DAISY_LINK)


def biped(name: str, left: list[Joint], lengths, foot: str, arms: bool = False) -> Design:
    legs = tuple(
        biped_leg(n, side, left, lengths, foot) for n, side in (("l", "left"), ("r", "right"))
    )
    if not arms:
        return Design(name, parts.PELVIS, legs)
    return Design(name, parts.ARMS_TORSO, legs + (arm("la", "left"), arm("ra", "right")))


# FloriArms arms [E]: shoulder pitch X5-9 on the torso side at z = 0.34 m, 0.25 m upper-arm tube,
# elbow X5-4, 0.20 m forearm tube (HEBI.md §6.1/6.2).
_ARM_LEFT = [
    Joint("shoulder", "X5-9", 0.0, -2.0, 2.0, -1.0, 1.0),
    Joint("elbow", "X5-4", -0.3, -2.2, 0.6, -0.8, 0.8),
]


def arm(name: str, side: str) -> Limb:
    shoulder, elbow = _side(_ARM_LEFT, side, name)
    s = 1.0 if side == "left" else -1.0
    lat = (0.0, s, 0.0)
    elements = (
        Act(shoulder),
        Adapter("tube", (0.0, s * 0.02, -0.25), lat, _DOWN, parts.tube_mass(0.25), False, 0.016),
        Act(elbow),
        Adapter("tube", (0.0, 0.0, -0.20), lat, _DOWN, parts.tube_mass(0.20), True, 0.016),
    )
    return Limb(name, (0.0, s * 0.15, 0.34), lat, _DOWN, elements)

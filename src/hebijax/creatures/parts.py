"""HEBI X-series parts: masses, centres of mass, inertias and frames, with their sources.

Every number carries a tag from `/work/shared/hebi/HEBI.md`: [S] sourced (path given there),
[D] derived from sourced numbers (formula shown), [E] estimate (listed in `xml/README.md`).

Frames follow HEBI's `actuator.xacro`: an actuator's input frame sits on the housing mounting face,
z is the rotation axis pointing to the output, and the output interface is at +z (offset).
Lengths in m, masses in kg, inertias in kg·m² as (ixx, iyy, izz, ixy, ixz, iyz) about the COM.
"""

from __future__ import annotations

import dataclasses
import math

Vec3 = tuple[float, float, float]
Inertia6 = tuple[float, float, float, float, float, float]


@dataclasses.dataclass(frozen=True)
class ActuatorPart:
    """One HEBI X-series actuator housing (input face → output interface)."""

    model: str
    mass: float
    offset: float  # input face → output along z
    com: Vec3  # in the input frame
    inertia: Inertia6
    box_half: Vec3  # visual housing box half sizes
    box_center: Vec3  # in the input frame
    peak_torque: float  # N·m (URDF effort)
    damping: float  # output-side joint damping, N·m·s/rad
    frictionloss: float  # output-side Coulomb friction, N·m


# X5 / X8 housing data [S: HD actuator.xacro; collision box from HD cwbollinger/simulation_masses].
_X5_COM: Vec3 = (-0.0142, -0.0031, 0.0165)
_X5_INERTIA: Inertia6 = (1.50e-4, 2.55e-4, 3.50e-4, 3.41e-5, 1.18e-5, 2.29e-6)
_X8_COM: Vec3 = (-0.0145, -0.0031, 0.0242)
_X8_INERTIA: Inertia6 = (2.46e-4, 3.80e-4, 4.63e-4, 4.44e-5, 2.66e-5, 4.22e-6)
_X5_BOX = ((0.055, 0.0365, 0.0155), (-0.0185, 0.0, 0.0155))
_X8_BOX = ((0.055, 0.0365, 0.0225), (-0.0185, 0.0, 0.0225))

# Joint damping / friction [S: HD actuator.xacro, "probably need to be tuned more"]:
# X5 0.1 / 0.1, X8 0.5 / 0.5. Masses and peak torques [S: HD actuator.xacro].
ACTUATORS: dict[str, ActuatorPart] = {
    "X5-4": ActuatorPart("X5-4", 0.335, 0.031, _X5_COM, _X5_INERTIA, *_X5_BOX, 7.0, 0.1, 0.1),
    "X5-9": ActuatorPart("X5-9", 0.360, 0.031, _X5_COM, _X5_INERTIA, *_X5_BOX, 13.0, 0.1, 0.1),
    "X8-9": ActuatorPart("X8-9", 0.480, 0.045, _X8_COM, _X8_INERTIA, *_X8_BOX, 20.0, 0.5, 0.5),
    "X8-16": ActuatorPart("X8-16", 0.500, 0.045, _X8_COM, _X8_INERTIA, *_X8_BOX, 38.0, 0.5, 0.5),
}

# Output-side armature of the hinge [E]: the rotor's reflected inertia J_rotor·N² sits on the
# motor side of the series-elastic element, which the actuator model integrates
# (hebijax.actuators), so the post-spring output joint carries none of it. A small value keeps
# explicit Euler well conditioned.
OUTPUT_ARMATURE = 0.002


@dataclasses.dataclass(frozen=True)
class BracketPart:
    """A rigid HEBI bracket: fixed input → output transform (xyz, rpy) and its mass."""

    name: str
    mass: float
    com: Vec3
    xyz: Vec3
    rpy: Vec3


_HP = math.pi / 2
# Heavy brackets [S: HD output.xacro transforms; bracket.xacro mass 0.215,
# COM (0, ±0.01125, 0.0275)]; the Outside variants' COMs are placed alike [E].
# Light brackets [S: HD output.xacro; bracket.xacro mass 0.100, COM (0, ±0.0215, 0.02)].
BRACKETS: dict[str, BracketPart] = {
    "X5HeavyLeftInside": BracketPart(
        "X5HeavyLeftInside", 0.215, (0.0, -0.01125, 0.0275), (0.0, -0.0225, 0.055), (-_HP, 0, 0)
    ),
    "X5HeavyRightInside": BracketPart(
        "X5HeavyRightInside", 0.215, (0.0, 0.01125, 0.0275), (0.0, 0.0225, 0.055), (_HP, 0, 0)
    ),
    "X5HeavyLeftOutside": BracketPart(
        "X5HeavyLeftOutside", 0.215, (0.0, 0.01875, 0.0275), (0.0, 0.0375, 0.055), (-_HP, 0, 0)
    ),
    "X5HeavyRightOutside": BracketPart(
        "X5HeavyRightOutside", 0.215, (0.0, -0.01875, 0.0275), (0.0, -0.0375, 0.055), (_HP, 0, 0)
    ),
    "X5LightLeft": BracketPart(
        "X5LightLeft", 0.100, (0.0, 0.0215, 0.02), (0.0, 0.043, 0.04), (-_HP, 0, 0)
    ),
    "X5LightRight": BracketPart(
        "X5LightRight", 0.100, (0.0, -0.0215, 0.02), (0.0, -0.043, 0.04), (_HP, 0, 0)
    ),
}
# Bracket inertia [E]: a uniform 6 cm cube of the bracket's mass, about the envelope of the heavy
# bracket's plates (62.5×10×50 and 87.5×77.5×15 mm [D: HD meshes PM-2149-01, PM-2150-01L]).
BRACKET_BOX_HALF: Vec3 = (0.03, 0.03, 0.03)

TUBE_RADIUS = 0.016  # [S: HD link.xacro, tube Ø32 mm]
TUBE_AXIS_OFFSET = 0.02  # tube axis above the mating face [S: HD link.xacro]


def tube_mass(extension: float) -> float:
    """HEBI tube link mass [S: HD link.xacro]: m = 0.4·(ext + 0.03) + 0.26 kg.

    E.g. ext = 0.325 m: 0.4·0.355 + 0.26 = 0.402 kg.
    """
    return 0.4 * (extension + 0.03) + 0.26


def tube_output(extension: float, twist: float) -> tuple[Vec3, Vec3]:
    """RightAngle→RightAngle tube: output xyz and rpy in the input frame [S: HD link.xacro].

    xyz = (ext, −sin(tw)·0.02, 0.02·(1 + cos tw)), rpy = (tw, 0, 0).
    """
    d = TUBE_AXIS_OFFSET
    return (extension, -math.sin(twist) * d, d * (1.0 + math.cos(twist))), (twist, 0.0, 0.0)


def tube_end_output(extension: float, twist: float) -> tuple[Vec3, Vec3]:
    """RightAngle→None tube (foot end): xyz (ext, 0, 0.02), rpy (π/2, tw+π/2, π/2) [S: HD]."""
    return (extension, 0.0, TUBE_AXIS_OFFSET), (_HP, twist + _HP, _HP)


@dataclasses.dataclass(frozen=True)
class FootPart:
    """A foot: its mass, collision shape and reference points (paper appendix: 1 or 8 points)."""

    kind: str  # "sphere" | "plate" | "skate"
    mass: float
    size: Vec3  # sphere: (r, 0, 0); plate: box half sizes; skate: (wheel r, wheel half-base, drop)
    points: int


# Sphere foot: mass 0.060 kg [S: Daisy HRDF end-effector]; radius 0.02 m [E].
SPHERE_FOOT = FootPart("sphere", 0.060, (0.02, 0.0, 0.0), 1)
# Plate foot: 0.20×0.10×0.01 m, 0.30 kg [E: HEBI.md §6.2]; 8 corner points (paper appendix).
PLATE_FOOT = FootPart("plate", 0.30, (0.10, 0.05, 0.005), 8)
# Passive skate [E]: two wheels r = 0.035 m, 0.14 m apart, axles 0.045 m below the ankle frame;
# frame 0.20 kg, each wheel 0.05 kg; 4 points on each wheel rim (paper appendix: 8 per foot).
SKATE_FOOT = FootPart("skate", 0.20, (0.035, 0.07, 0.045), 8)
SKATE_WHEEL_MASS = 0.05  # [E]
SKATE_WHEEL_DAMPING = 0.001  # N·m·s/rad, free-spinning bearings [E]
FEET: dict[str, FootPart] = {"sphere": SPHERE_FOOT, "plate": PLATE_FOOT, "skate": SKATE_FOOT}


@dataclasses.dataclass(frozen=True)
class ChassisPart:
    """The torso rigid body: mass, COM and a collision box (centre, half sizes)."""

    name: str
    mass: float
    com: Vec3
    box_center: Vec3
    box_half: Vec3


# Daisy chassis: 5.0 kg, COM (0.05, 0, 0.075) [S: HD Daisy.hrdf]; box 0.42×0.26×0.09 m [E].
DAISY_CHASSIS = ChassisPart(
    "daisy", 5.0, (0.05, 0.0, 0.075), (0.0, 0.0, 0.075), (0.21, 0.13, 0.045)
)
# Biped pelvis: 4.0 kg [E: HEBI.md §6.2], box 0.16×0.30×0.12 m [E].
PELVIS = ChassisPart("pelvis", 4.0, (0.0, 0.0, 0.06), (0.0, 0.0, 0.06), (0.08, 0.15, 0.06))
# FloriArms torso: pelvis plus an upper-body frame (1.0 kg [E]) up to the shoulders at z = 0.40 m.
ARMS_TORSO = ChassisPart("arms_torso", 5.0, (0.0, 0.0, 0.12), (0.0, 0.0, 0.2), (0.08, 0.15, 0.2))


def box_inertia(mass: float, half: Vec3) -> Inertia6:
    """Uniform box about its centre: ixx = m/3·(hy² + hz²) etc. (half sizes h)."""
    hx, hy, hz = half
    return (
        mass / 3 * (hy**2 + hz**2),
        mass / 3 * (hx**2 + hz**2),
        mass / 3 * (hx**2 + hy**2),
        0.0,
        0.0,
        0.0,
    )


def rod_inertia(mass: float, length: float, radius: float) -> Inertia6:
    """Thin-walled tube along x: ixx = m r², iyy = izz = m (L²/12 + r²/2)."""
    side = mass * (length**2 / 12 + radius**2 / 2)
    return (mass * radius**2, side, side, 0.0, 0.0, 0.0)

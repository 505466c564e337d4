"""Declarative creature designs: limbs as chains of HEBI parts, joint data per actuated joint.

A `Design` is plain data; `builder.build_mjspec` turns it into MJCF. Two chain styles exist:
HRDF-style elements (`Act`, `Bracket`, `Tube`) use HEBI's sourced transforms (Daisy, Dog);
`Adapter` places the next frame by an offset and axis in the torso frame at q = 0, for the
bipeds whose geometry is not public (estimates, see xml/README.md).
"""

from __future__ import annotations

import dataclasses

from hebijax.creatures import parts

Vec3 = tuple[float, float, float]


@dataclasses.dataclass(frozen=True)
class Joint:
    """One actuated hinge: HEBI model, default pose α, absolute range, action bounds δ (rad)."""

    name: str
    model: str
    default: float
    low: float
    high: float
    d_low: float
    d_high: float

    def __post_init__(self):
        if self.model not in parts.ACTUATORS:
            raise ValueError(
                f"Joint {self.name!r}: model {self.model!r} not in {sorted(parts.ACTUATORS)}"
            )
        if not self.low <= self.default <= self.high:
            raise ValueError(f"Joint {self.name!r}: default {self.default} outside range")
        eps = 1e-9
        lo, hi = self.default + self.d_low, self.default + self.d_high
        if not (self.low - eps <= lo and hi <= self.high + eps):
            raise ValueError(f"Joint {self.name!r}: α+δ leaves the joint range")


@dataclasses.dataclass(frozen=True)
class Act:
    """A HEBI actuator at the current frame; the chain continues on its output."""

    joint: Joint


@dataclasses.dataclass(frozen=True)
class Bracket:
    kind: str


@dataclasses.dataclass(frozen=True)
class Tube:
    """A HEBI tube link (RightAngle input); `end` makes it the RightAngle→None foot end."""

    extension: float
    twist: float
    end: bool = False
    collide: bool = False


@dataclasses.dataclass(frozen=True)
class Adapter:
    """A rigid piece to the next frame: offset and axes in the torso frame at q = 0 [E]."""

    label: str
    offset: Vec3
    z: Vec3
    x: Vec3
    mass: float
    collide: bool = False
    radius: float = 0.02


@dataclasses.dataclass(frozen=True)
class Foot:
    """A foot at the current frame; `offset` (torso axes at q = 0) moves its centre."""

    kind: str
    offset: Vec3 = (0.0, 0.0, 0.0)


Element = Act | Bracket | Tube | Adapter | Foot


@dataclasses.dataclass(frozen=True)
class Limb:
    """A chain of elements from a mount frame on the torso (position, rotation as z/x axes)."""

    name: str
    mount_pos: Vec3
    mount_z: Vec3
    mount_x: Vec3
    elements: tuple[Element, ...]

    @property
    def joints(self) -> tuple[Joint, ...]:
        return tuple(e.joint for e in self.elements if isinstance(e, Act))

    @property
    def foot(self) -> Foot | None:
        feet = [e for e in self.elements if isinstance(e, Foot)]
        return feet[0] if feet else None


@dataclasses.dataclass(frozen=True)
class Design:
    name: str
    chassis: parts.ChassisPart
    limbs: tuple[Limb, ...]

    @property
    def joints(self) -> tuple[Joint, ...]:
        return tuple(j for limb in self.limbs for j in limb.joints)

    @property
    def legs(self) -> tuple[Limb, ...]:
        return tuple(limb for limb in self.limbs if limb.foot is not None)


def mirror_joint(j: Joint, name: str) -> Joint:
    """The mirror image (HEBI's convention: mirrored limbs have negated angles)."""
    return Joint(name, j.model, -j.default, -j.high, -j.low, -j.d_high, -j.d_low)

"""Build a creature's MJCF from a `Design` with `mujoco.MjSpec` (one builder for the whole zoo).

Body layout: the torso (free joint `root`) carries the chassis and, as jointless child bodies
`<joint>_housing`, the actuator housings mounted on it (their IMUs give the torso estimate).
Every actuated hinge `<joint>` moves a body `<joint>_link` that lumps the parts rigidly attached to
that actuator's output (brackets, tubes, the next housing, the foot); the lumped mass, COM and
inertia follow HEBI's part data (`parts.py`) by the parallel-axis theorem.

Names resolved later by `spec.resolve_spec`: hinge and `motor` actuator `<joint>`, IMU site
`<joint>_imu` (the housing's input frame, z = rotation axis), foot points `<limb>_foot_p<k>`,
torso body and site `torso`, passive wheels `<limb>_wheel_{front,back}`.

Collisions (contype/conaffinity): terrain geoms have conaffinity 0 (floor contype 1, pedestals 2),
robot geoms contype 0, so only robot↔terrain pairs exist (no self-collisions); the robot collides
with its feet (spheres, plate boxes, wheel spheres), the torso box and the capsules of the
limbs marked `collide` (lower legs; for bipeds also thighs, for FloriArms the forearms) and the
torso box.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from hebijax.creatures import design as dz
from hebijax.creatures import parts
from hebijax.creatures.frames import Lump, Transform, frame_from_axes, quat, rpy, vec
from hebijax.creatures.parts import rod_inertia

TIMESTEP = 0.0025  # s; 10 physics steps per 25 ms control step (docs/CONTRACTS.md)
SOLVER_ITERATIONS = 4  # ECOSYSTEM.md §7.3
LS_ITERATIONS = 8
# Friction cone and frictional-to-normal impedance ratio. With pyramidal cones and impratio 1,
# MuJoCo's soft friction let feet creep under a static load: Daisy4 holding its default pose with
# the kit-era HEBI gains (shoulder 30 N·m/rad) slid its feet 15 cm and sank onto its belly within
# 20 s, in MJX and CPU MuJoCo alike. Pyramidal cones with impratio 10-100 remove the creep but blow
# up the plate-footed bipeds under a push (MuJoCo's docs warn against high impratio with pyramidal
# cones); elliptic cones with impratio 10 do both: Daisy4 holds 0.079-0.081 m for 20 s and the
# push tests stay stable. See xml/README.md.
CONE = mujoco.mjtCone.mjCONE_ELLIPTIC
IMPRATIO = 10.0
FRICTION = (1.0, 0.005, 0.0001)  # sliding, torsional, rolling [E]

ROBOT_CONTACT = {"contype": 0, "conaffinity": 3}  # floor (bit 1) and pedestals (bit 2)
TORSO_CONTACT = ROBOT_CONTACT
VISUAL_ONLY = {"contype": 0, "conaffinity": 0, "group": 1}

RGBA = {
    "torso": [0.25, 0.25, 0.3, 1.0],
    "housing": [0.8, 0.15, 0.1, 1.0],
    "bracket": [0.6, 0.6, 0.62, 1.0],
    "tube": [0.15, 0.15, 0.15, 1.0],
    "foot": [0.1, 0.1, 0.1, 1.0],
    "wheel": [0.9, 0.75, 0.1, 1.0],
}

_SPHERE = mujoco.mjtGeom.mjGEOM_SPHERE
_CAPSULE = mujoco.mjtGeom.mjGEOM_CAPSULE
_BOX = mujoco.mjtGeom.mjGEOM_BOX


@dataclasses.dataclass
class _Cursor:
    """Where the chain continues: a body, a frame in it, and that frame in the torso at q = 0."""

    body: mujoco.MjsBody
    frame: Transform
    world: Transform

    def advance(self, local: Transform) -> None:
        self.frame = self.frame @ local
        self.world = self.world @ local


class _Builder:
    def __init__(self, spec: mujoco.MjSpec, torso: mujoco.MjsBody):
        self.spec = spec
        self.torso = torso
        self.lumps: dict[str, Lump] = {}
        self.bodies: dict[str, mujoco.MjsBody] = {"torso": torso}

    def lump(self, body: mujoco.MjsBody) -> Lump:
        return self.lumps.setdefault(body.name, Lump())

    def geom(self, body, frame: Transform, kind, size, rgba, collide, **kw) -> None:
        """collide: False (visual only), True (floor and pedestals) or a dict of contact bits."""
        flags = collide if isinstance(collide, dict) else ROBOT_CONTACT if collide else VISUAL_ONLY
        body.add_geom(
            type=kind,
            size=vec(list(size) + [0.0] * (3 - len(size))),
            pos=vec(frame.pos),
            quat=quat(frame.rot),
            rgba=rgba,
            mass=0.0,
            friction=list(FRICTION),
            **flags,
            **kw,
        )

    def segment(self, body, a, b, radius, rgba, collide: bool) -> None:
        """A capsule from point a to point b (body frame)."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        length = np.linalg.norm(b - a)
        if length < 1e-6:
            return
        rot = frame_from_axes(b - a, _any_perpendicular(b - a))
        frame = Transform.of((a + b) / 2, rot)
        self.geom(body, frame, _CAPSULE, (radius, length / 2), rgba, collide)

    # ---- elements -------------------------------------------------------------------------
    def actuator(self, cur: _Cursor, joint: dz.Joint) -> None:
        part = parts.ACTUATORS[joint.model]
        if cur.body is self.torso:
            housing = cur.body.add_body(
                name=f"{joint.name}_housing", pos=vec(cur.frame.pos), quat=quat(cur.frame.rot)
            )
            self.bodies[housing.name] = housing
            cur.body, cur.frame = housing, Transform.identity()
        self.lump(cur.body).add_part(cur.frame, part.mass, part.com, part.inertia)
        box = cur.frame @ Transform.of(part.box_center)
        self.geom(cur.body, box, _BOX, part.box_half, RGBA["housing"], collide=False)
        cur.body.add_site(
            name=f"{joint.name}_imu", pos=vec(cur.frame.pos), quat=quat(cur.frame.rot), size=[0.01]
        )
        out = cur.frame @ Transform.of((0.0, 0.0, part.offset))
        link = cur.body.add_body(name=f"{joint.name}_link", pos=vec(out.pos), quat=quat(out.rot))
        link.add_joint(
            name=joint.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 0.0, 1.0],
            range=[joint.low, joint.high],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            damping=part.damping,
            frictionloss=part.frictionloss,
            armature=parts.OUTPUT_ARMATURE,
        )
        self.bodies[link.name] = link
        cur.world = cur.world @ Transform.of((0.0, 0.0, part.offset))
        cur.body, cur.frame = link, Transform.identity()

    def bracket(self, cur: _Cursor, b: dz.Bracket) -> None:
        part = parts.BRACKETS[b.kind]
        inertia = parts.box_inertia(part.mass, parts.BRACKET_BOX_HALF)
        self.lump(cur.body).add_part(cur.frame, part.mass, part.com, inertia)
        out = Transform.of(part.xyz, rpy(*part.rpy))
        self.segment(
            cur.body, cur.frame.pos, cur.frame.apply(out.pos), 0.02, RGBA["bracket"], False
        )
        cur.advance(out)

    def tube(self, cur: _Cursor, t: dz.Tube) -> None:
        mass = parts.tube_mass(t.extension)
        d = parts.TUBE_AXIS_OFFSET
        com = (t.extension / 2, 0.0, d)
        inertia = rod_inertia(mass, t.extension + 0.03, parts.TUBE_RADIUS)
        self.lump(cur.body).add_part(cur.frame, mass, com, inertia)
        a, b = cur.frame.apply((0.0, 0.0, d)), cur.frame.apply((t.extension, 0.0, d))
        self.segment(cur.body, a, b, parts.TUBE_RADIUS, RGBA["tube"], t.collide)
        xyz, ang = (parts.tube_end_output if t.end else parts.tube_output)(t.extension, t.twist)
        cur.advance(Transform.of(xyz, rpy(*ang)))

    def adapter(self, cur: _Cursor, a: dz.Adapter) -> None:
        """Rigid piece [E]: offset and axes given in the torso frame at q = 0."""
        inv = cur.world.rot.T
        local = Transform.of(inv @ np.asarray(a.offset), inv @ frame_from_axes(a.z, a.x))
        end = cur.frame.apply(local.pos)
        if a.mass > 0:
            axis = end - cur.frame.pos
            rod = Transform.of((cur.frame.pos + end) / 2, _rod_frame(axis))
            inertia = rod_inertia(a.mass, float(np.linalg.norm(axis)), a.radius)
            self.lump(cur.body).add_part(rod, a.mass, (0.0, 0.0, 0.0), inertia)
        rgba = RGBA["tube"] if a.label == "tube" else RGBA["bracket"]
        self.segment(cur.body, cur.frame.pos, end, a.radius, rgba, a.collide)
        cur.advance(local)

    def foot(self, cur: _Cursor, limb: str, f: dz.Foot) -> None:
        part = parts.FEET[f.kind]
        inv = cur.world.rot.T
        center = Transform.of(cur.frame.apply(inv @ np.asarray(f.offset)), cur.frame.rot @ inv)
        if f.kind == "sphere":
            self._sphere_foot(cur.body, center, limb, part)
        elif f.kind == "plate":
            self._plate_foot(cur.body, center, limb, part)
        else:
            self._skate(cur.body, center, limb, part)

    def _sphere_foot(self, body, center: Transform, limb: str, part: parts.FootPart) -> None:
        r = part.size[0]
        self.lump(body).add(part.mass, center.pos, np.eye(3) * 0.4 * part.mass * r**2)
        self.geom(body, center, _SPHERE, (r,), RGBA["foot"], collide=True)
        body.add_site(name=f"{limb}_foot_p0", pos=vec(center.pos), size=[0.005])

    def _plate_foot(self, body, center: Transform, limb: str, part: parts.FootPart) -> None:
        half = np.asarray(part.size)
        self.lump(body).add_part(center, part.mass, (0, 0, 0), parts.box_inertia(part.mass, half))
        self.geom(body, center, _BOX, half, RGBA["foot"], collide=True)
        for k, corner in enumerate(_corners(half)):
            body.add_site(name=f"{limb}_foot_p{k}", pos=vec(center.apply(corner)), size=[0.005])

    def _skate(self, body, center: Transform, limb: str, part: parts.FootPart) -> None:
        r, half_base, drop = part.size
        frame_half = (half_base, 0.015, 0.01)
        self.lump(body).add_part(
            center, part.mass, (0, 0, 0), parts.box_inertia(part.mass, frame_half)
        )
        self.geom(body, center, _BOX, frame_half, RGBA["bracket"], collide=False)
        for w, (label, sx) in enumerate((("front", 1.0), ("back", -1.0))):
            axle = center @ Transform.of((sx * half_base, 0.0, -drop))
            wheel = body.add_body(
                name=f"{limb}_wheel_{label}", pos=vec(axle.pos), quat=quat(axle.rot)
            )
            wheel.add_joint(
                name=f"{limb}_wheel_{label}",
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=[0.0, 1.0, 0.0],
                damping=parts.SKATE_WHEEL_DAMPING,
            )
            self.bodies[wheel.name] = wheel
            self.lump(wheel).add(
                parts.SKATE_WHEEL_MASS, (0, 0, 0), np.eye(3) * 0.4 * parts.SKATE_WHEEL_MASS * r**2
            )
            self.geom(wheel, Transform.identity(), _SPHERE, (r,), RGBA["wheel"], collide=True)
            for k in range(4):
                ang = k * np.pi / 2
                p = (r * np.cos(ang), 0.0, r * np.sin(ang))
                wheel.add_site(name=f"{limb}_foot_p{4 * w + k}", pos=vec(p), size=[0.005])

    # ---- assembly -------------------------------------------------------------------------
    def limb(self, limb: dz.Limb) -> None:
        mount = Transform.of(limb.mount_pos, frame_from_axes(limb.mount_z, limb.mount_x))
        cur = _Cursor(self.torso, mount, mount)
        for e in limb.elements:
            if isinstance(e, dz.Act):
                self.actuator(cur, e.joint)
            elif isinstance(e, dz.Bracket):
                self.bracket(cur, e)
            elif isinstance(e, dz.Tube):
                self.tube(cur, e)
            elif isinstance(e, dz.Adapter):
                self.adapter(cur, e)
            else:
                self.foot(cur, limb.name, e)

    def finish_inertia(self) -> None:
        for name, lump in sorted(self.lumps.items()):
            m, c, inertia = lump.total()
            body = self.bodies[name]
            body.mass = round(m, 9)
            body.ipos = vec(c)
            body.fullinertia = vec(
                [inertia[0, 0], inertia[1, 1], inertia[2, 2]] + _offdiag(inertia)
            )
            body.explicitinertial = True


def _offdiag(inertia: np.ndarray) -> list[float]:
    return [inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _corners(half: np.ndarray) -> list[np.ndarray]:
    return [half * np.array([sx, sy, sz]) for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]


def _rod_frame(axis: np.ndarray) -> np.ndarray:
    """Rotation whose x column is along `axis` (identity for a zero-length piece)."""
    if np.linalg.norm(axis) < 1e-9:
        return np.eye(3)
    return frame_from_axes(_any_perpendicular(axis), axis)


def _any_perpendicular(v: np.ndarray) -> np.ndarray:
    v = v / np.linalg.norm(v)
    trial = np.array([0.0, 0.0, 1.0]) if abs(v[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    return trial - np.dot(trial, v) * v


def _base_spec(name: str) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = name
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = TIMESTEP
    spec.option.iterations = SOLVER_ITERATIONS
    spec.option.ls_iterations = LS_ITERATIONS
    spec.option.impratio = IMPRATIO
    spec.option.cone = CONE
    spec.option.disableflags = int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    spec.visual.global_.offwidth = 960
    spec.visual.global_.offheight = 720
    return spec


def _add_torso(b: _Builder, chassis: parts.ChassisPart) -> None:
    torso = b.torso
    torso.add_freejoint(name="root")
    torso.add_site(name="torso", pos=[0.0, 0.0, 0.0], size=[0.02])
    torso.add_light(
        name="spot",
        pos=[0.0, 0.0, 4.0],
        dir=[0.0, 0.0, -1.0],
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        type=mujoco.mjtLightType.mjLIGHT_SPOT,
        cutoff=30.0,
        castshadow=True,
    )
    inertia = parts.box_inertia(chassis.mass, chassis.box_half)
    b.lump(torso).add_part(Transform.of(chassis.com), chassis.mass, (0, 0, 0), inertia)
    frame = Transform.of(chassis.box_center)
    b.geom(torso, frame, _BOX, chassis.box_half, RGBA["torso"], collide=TORSO_CONTACT)


def build_robot(design: dz.Design) -> mujoco.MjSpec:
    """The robot alone (no terrain, no lights), torso origin at z = 0, joints at 0."""
    spec = _base_spec(design.name)
    torso = spec.worldbody.add_body(name="torso", pos=[0.0, 0.0, 0.0])
    b = _Builder(spec, torso)
    _add_torso(b, design.chassis)
    for limb in design.limbs:
        b.limb(limb)
    b.finish_inertia()
    for joint in design.joints:
        spec.add_actuator(
            name=joint.name,
            target=joint.name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=[1.0, 0, 0, 0, 0, 0],
        )
    return spec

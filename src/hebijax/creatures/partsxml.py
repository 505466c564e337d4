"""Standalone MJCF of each HEBI part (xml/parts/), generated with the creature builder's own code.

Each file holds one body `part` whose inertial is the part's (HEBI masses/COMs/inertias, see
`parts.py`), its visual/collision geoms, and sites `input` (the mounting frame) and `output` (where
the next part attaches). Feet carry their reference-point sites `foot_p<k>`.
"""

from __future__ import annotations

import mujoco

from hebijax.creatures import builder, parts
from hebijax.creatures import design as dz
from hebijax.creatures.frames import Transform, quat, vec

EXAMPLE_TUBE = 0.325  # the Daisy link; other lengths follow parts.tube_mass / tube_output


def _start(name: str):
    spec = builder._base_spec(name)
    body = spec.worldbody.add_body(name="part")
    b = builder._Builder(spec, torso=spec.worldbody)
    b.bodies["part"] = body
    body.add_site(name="input", size=[0.005])
    return spec, b, builder._Cursor(body, Transform.identity(), Transform.identity())


def _finish(spec: mujoco.MjSpec, b, cur) -> str:
    if cur.body.name == "part":
        cur.body.add_site(
            name="output", pos=vec(cur.frame.pos), quat=quat(cur.frame.rot), size=[0.005]
        )
    b.finish_inertia()
    spec.compile()
    return spec.to_xml()


def actuator_xml(model: str) -> str:
    spec, b, cur = _start(model)
    part = parts.ACTUATORS[model]
    b.lump(cur.body).add_part(cur.frame, part.mass, part.com, part.inertia)
    box = Transform.of(part.box_center)
    b.geom(cur.body, box, builder._BOX, part.box_half, builder.RGBA["housing"], collide=False)
    cur.body.add_site(name=f"{model}_imu", size=[0.01])
    cur.frame = Transform.of((0.0, 0.0, part.offset))
    return _finish(spec, b, cur)


def bracket_xml(kind: str) -> str:
    spec, b, cur = _start(kind)
    b.bracket(cur, dz.Bracket(kind))
    return _finish(spec, b, cur)


def tube_xml(end: bool) -> str:
    spec, b, cur = _start("tube_end" if end else "tube")
    b.tube(cur, dz.Tube(EXAMPLE_TUBE, 0.0 if end else 3.141592653589793, end=end, collide=True))
    return _finish(spec, b, cur)


def foot_xml(kind: str) -> str:
    spec, b, cur = _start(f"{kind}_foot")
    b.foot(cur, "part", dz.Foot(kind))
    b.lump(cur.body)  # skate wheels are child bodies; the frame stays on `part`
    return _finish(spec, b, cur)


def chassis_xml() -> str:
    spec, b, cur = _start("daisy_chassis")
    chassis = parts.DAISY_CHASSIS
    inertia = parts.box_inertia(chassis.mass, chassis.box_half)
    b.lump(cur.body).add_part(Transform.of(chassis.com), chassis.mass, (0, 0, 0), inertia)
    b.geom(
        cur.body,
        Transform.of(chassis.box_center),
        builder._BOX,
        chassis.box_half,
        builder.RGBA["torso"],
        collide=builder.TORSO_CONTACT,
    )
    return _finish(spec, b, cur)


def all_parts_xml() -> dict[str, str]:
    out = {model: actuator_xml(model) for model in parts.ACTUATORS}
    out |= {kind: bracket_xml(kind) for kind in parts.BRACKETS}
    out |= {"tube": tube_xml(False), "tube_end": tube_xml(True)}
    out |= {f"{kind}_foot": foot_xml(kind) for kind in parts.FEET}
    out["daisy_chassis"] = chassis_xml()
    return out

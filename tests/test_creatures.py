"""The creature zoo: specs, masses, kinematics, generated MJCF, MJX stepping and standing."""

from __future__ import annotations

import dataclasses
import functools
import json

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from hebijax import creatures
from hebijax.creatures import __main__ as cli
from hebijax.creatures import parts, partsxml
from hebijax.creatures.frames import Lump, Transform, rot_x

# name → (act_dim, feet, points per foot): seed paper Table 4 and appendix.
EXPECTED = {
    "daisy6": (18, 6, 1),
    "daisy4": (12, 4, 1),
    "daisy3": (9, 3, 1),
    "dog": (12, 4, 1),
    "florence": (12, 2, 8),
    "flori": (12, 2, 8),
    "flori_arms": (16, 2, 8),
    "florence_skates": (12, 2, 8),
    "flori_skates": (12, 2, 8),
}
MULTI_LEGGED = ("daisy6", "daisy4", "daisy3", "dog")
PD_KP, PD_KD = 1000.0, 5.0  # stiff test-only hold: τ = kp(α − q) − kd q̇


def test_registry_names_and_unknown_name():
    assert set(EXPECTED) == set(creatures.names())
    with pytest.raises(ValueError, match="known creatures.*daisy6"):
        creatures.load("daisy7")
    with pytest.raises(ValueError, match="known terrains"):
        creatures.load("daisy4", terrain="lava")


@pytest.mark.parametrize("name", list(EXPECTED))
def test_dimensions(name):
    s = creatures.load(name).spec
    act, feet, points = EXPECTED[name]
    assert (s.act_dim, s.n_feet, s.points_per_foot) == (act, feet, points)
    assert len(s.foot_site_ids) == feet and all(len(f) == points for f in s.foot_site_ids)
    for field in ("joint_names", "hebi_models", "joint_qpos_adr", "joint_dof_adr", "actuator_ids"):
        assert len(getattr(s, field)) == act, field
    assert len(s.imu_site_ids) == act
    assert len(s.init_qpos) == creatures.load(name).mj_model.nq


def test_tube_mass_hand_values():
    # 0.4·(0.325 + 0.03) + 0.26 = 0.142 + 0.26 = 0.402 kg (HEBI.md §4)
    assert parts.tube_mass(0.325) == pytest.approx(0.402)
    # 0.4·(0.40 + 0.03) + 0.26 = 0.172 + 0.26 = 0.432 kg
    assert parts.tube_mass(0.40) == pytest.approx(0.432)


def test_lump_parallel_axis_hand_values():
    # Two 1 kg points at x = ±0.1 m: COM 0, iyy = izz = 2·1·0.1² = 0.02, ixx = 0.
    lump = Lump()
    lump.add(1.0, (0.1, 0, 0), np.zeros((3, 3)))
    lump.add(1.0, (-0.1, 0, 0), np.zeros((3, 3)))
    m, c, inertia = lump.total()
    assert m == 2.0 and np.allclose(c, 0)
    assert np.allclose(np.diag(inertia), [0.0, 0.02, 0.02])
    # A part rotated 90° about x swaps its iyy and izz: diag(1, 2, 3) → diag(1, 3, 2).
    lump = Lump()
    lump.add_part(Transform.of((0, 0, 0), rot_x(np.pi / 2)), 1.0, (0, 0, 0), (1, 2, 3, 0, 0, 0))
    assert np.allclose(np.diag(lump.total()[2]), [1, 3, 2])


def test_daisy_masses():
    # HRDF: leg 0.48+0.215+0.50+0.402+0.48+0.402+0.06 = 2.539 kg; 6·2.539 + 5.0 = 20.234 kg.
    assert creatures.load("daisy6").spec.mass_kg == pytest.approx(20.234, abs=1e-6)
    assert 0.9 * 20.0 <= creatures.load("daisy6").spec.mass_kg <= 1.1 * 21.0
    # Daisy4: 4·2.539 + 5 = 15.156; Daisy3: 3·2.539 + 5 = 12.617.
    assert creatures.load("daisy4").spec.mass_kg == pytest.approx(15.156, abs=1e-6)
    assert creatures.load("daisy3").spec.mass_kg == pytest.approx(12.617, abs=1e-6)


def _kinematics(creature, qpos):
    d = mujoco.MjData(creature.mj_model)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(creature.mj_model, d)
    return d


def test_daisy_front_left_foot_at_zero_pose():
    # HEBI.md §5 [D]: at q = 0 the front-left foot is 0.65 m radially beyond the 0.2375 m mount at
    # 30°, 0.0425 m to the leg's left... composed: (0.790, 0.407, 0.100) in the body frame.
    c = creatures.load("daisy6")
    qpos = np.array(c.spec.init_qpos)
    qpos[7:] = 0.0
    d = _kinematics(c, qpos)
    torso = d.xpos[c.spec.torso_body_id]
    foot = d.site_xpos[c.spec.foot_site_ids[0][0]] - torso
    assert np.allclose(foot, [0.790, 0.407, 0.100], atol=1e-3)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_default_pose_touches_floor(name):
    c = creatures.load(name)
    d = _kinematics(c, np.array(c.spec.init_qpos))
    m = c.mj_model
    np.testing.assert_allclose(d.qpos[list(c.spec.joint_qpos_adr)], c.spec.default_pose)
    lowest = creatures._lowest_point(m, d)
    assert abs(lowest) < 1e-5
    # The lowest foot reference point sits one foot radius (spheres) or on the floor (plates).
    feet_z = [d.site_xpos[i][2] for f in c.spec.foot_site_ids for i in f]
    assert min(feet_z) < 0.05


@pytest.mark.parametrize("name", list(EXPECTED))
def test_spec_consistent_with_model(name):
    c = creatures.load(name)
    m, s = c.mj_model, c.spec
    hash(s)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"  # type: ignore[misc]
    for i, a in enumerate(s.actuator_ids):
        joint = m.actuator_trnid[a, 0]
        assert m.jnt_qposadr[joint] == s.joint_qpos_adr[i]
        assert m.jnt_dofadr[joint] == s.joint_dof_adr[i]
        assert m.actuator_gear[a, 0] == 1.0 and not m.actuator_ctrllimited[a]
        assert m.actuator_biastype[a] == 0 and m.actuator_gainprm[a, 0] == 1.0
    alpha, lo, hi = map(np.array, (s.default_pose, s.action_low, s.action_high))
    assert np.all(alpha + lo >= np.array(s.joint_range_low) - 1e-9)
    assert np.all(alpha + hi <= np.array(s.joint_range_high) + 1e-9)
    assert set(s.hebi_models) <= {"X5-4", "X5-9", "X8-9", "X8-16"}
    assert s.torso_module_body_ids and all(
        m.body_parentid[b] == s.torso_body_id for b in s.torso_module_body_ids
    )
    assert m.site_bodyid[s.torso_site_id] == s.torso_body_id
    assert np.allclose(m.site_pos[s.torso_site_id], 0) and s.root_qpos_adr == 0
    assert s.pedestal_geom_ids == () and s.terrain == "flat"
    wheels = 4 if name.endswith("_skates") else 0  # two passive wheels per skate, two skates
    assert len(s.wheel_qpos_adr) == len(s.wheel_dof_adr) == wheels
    assert m.nu == s.act_dim  # wheels are passive


def test_skate_points_ride_on_the_wheels():
    # 4 points per wheel on its rim (radius 0.035 m), in the wheel body: they turn with it.
    c = creatures.load("florence_skates")
    m, s = c.mj_model, c.spec
    wheel_bodies = {m.jnt_bodyid[j] for j in range(m.njnt) if "_wheel_" in m.joint(j).name}
    for foot in s.foot_site_ids:
        assert {m.site_bodyid[i] for i in foot} <= wheel_bodies
        assert np.allclose(np.linalg.norm(m.site_pos[list(foot)], axis=1), 0.035)


def test_plate_points_are_corners():
    # 8 corners of the 0.20×0.10×0.01 m plate: pairwise spans 0.20, 0.10, 0.01 m.
    c = creatures.load("florence")
    d = _kinematics(c, np.array(c.spec.init_qpos))
    pts = d.site_xpos[list(c.spec.foot_site_ids[0])]
    span = np.ptp(pts, axis=0)
    assert np.allclose(sorted(span), [0.01, 0.10, 0.20], atol=1e-6)
    assert min(pts[:, 2]) == pytest.approx(0.0, abs=1e-6)


def test_daisy_legs_and_models():
    s = creatures.load("daisy6").spec
    assert s.joint_names[:3] == ("lf_base", "lf_shoulder", "lf_elbow")
    assert s.hebi_models[:3] == ("X8-9", "X8-16", "X8-9")
    # Six base modules (J1) sit on the chassis: their IMUs give the torso estimate.
    assert len(s.torso_module_body_ids) == 6


@pytest.mark.parametrize("name", list(EXPECTED))
def test_checked_in_xml_equals_builder(name, repo_root):
    path = repo_root / "xml" / "creatures" / f"{name}.xml"
    assert path.read_text() == creatures.build_xml(name), (
        "run python -m hebijax.creatures --write-xml"
    )


def test_checked_in_parts_equal_builder(repo_root):
    for name, text in partsxml.all_parts_xml().items():
        path = repo_root / "xml" / "parts" / f"{name}.xml"
        assert path.read_text() == text, name
        mujoco.MjModel.from_xml_string(text)


def test_cli_json(capsys):
    assert cli.main(["--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["daisy6"]["act_dim"] == 18 and rows["daisy6"]["mass_kg"] == pytest.approx(20.234)
    # Paper Table 4 obs dims (h = 2).
    paper = {"daisy6": 244, "daisy4": 166, "dog": 166, "daisy3": 127, "florence": 238}
    paper |= {"flori": 238, "flori_arms": 282}
    assert {n: rows[n]["obs_dim"] for n in paper} == paper


def test_paper_obs_dim_hand_values():
    # 11·12 + 2·(2 + 2·8·3 + 3) = 132 + 2·53 = 238 (Florence, Table 4)
    assert cli.paper_obs_dim(12, 2, 8) == 238
    # 11·16 + 2·53 = 176 + 106 = 282 (FloriArms)
    assert cli.paper_obs_dim(16, 2, 8) == 282


def _rollout(creature, kp, kd, steps):
    """PD hold of the default pose for `steps` physics steps: final qpos [nq]."""
    s, m = creature.spec, creature.mjx_model
    alpha = jnp.asarray(s.default_pose)  # [A]
    qa, va = jnp.asarray(s.joint_qpos_adr), jnp.asarray(s.joint_dof_adr)
    d = mjx.make_data(m).replace(qpos=jnp.asarray(s.init_qpos))

    def body(_, d):
        return mjx.step(m, d.replace(ctrl=kp * (alpha - d.qpos[qa]) - kd * d.qvel[va]))

    return jax.lax.fori_loop(0, steps, body, d).qpos


@functools.cache
def _jitted(name):
    return jax.jit(functools.partial(_rollout, creatures.load(name)))


def _roll_pitch(q):
    w, x, y, z = q
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    return roll, pitch


@pytest.mark.parametrize("name", list(EXPECTED))
def test_mjx_steps_and_stands(name):
    creature = creatures.load(name)
    run = _jitted(name)
    limp = np.asarray(run(0.0, 0.0, 400))  # 1 s, zero torque
    assert np.isfinite(limp).all()
    held = np.asarray(run(PD_KP, PD_KD, 800))  # 2 s of position holding
    assert np.isfinite(held).all()
    if name in MULTI_LEGGED:
        h0 = creature.spec.init_qpos[2]
        assert (h0 - held[2]) / h0 < 0.10
        roll, pitch = _roll_pitch(held[3:7])
        assert abs(roll) < 0.15 and abs(pitch) < 0.15


def test_render_small_image():
    from hebijax import render

    image = render.render_creature("daisy4", width=64, height=48)
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8
    assert image.std() > 5  # not a blank frame


def test_creature_hashable_by_identity():
    c = creatures.load("daisy4")
    assert hash(c) == hash(creatures.load("daisy4"))  # cached: the same object
    assert {c: 1}[c] == 1


def test_joint_validation_and_mirror():
    from hebijax.creatures.design import Joint, mirror_joint

    with pytest.raises(ValueError, match="model 'X9-1' not in"):
        Joint("j", "X9-1", 0.0, -1.0, 1.0, -0.1, 0.1)
    with pytest.raises(ValueError, match="default 2.0 outside range"):
        Joint("j", "X8-9", 2.0, -1.0, 1.0, -0.1, 0.1)
    with pytest.raises(ValueError, match="α\\+δ leaves"):
        Joint("j", "X8-9", 0.9, -1.0, 1.0, -0.1, 0.2)  # 0.9 + 0.2 = 1.1 > 1.0
    # Left elbow α = −1.9, range (−2.6, 0.5), δ (−0.6, 0.6) → right: 1.9, (−0.5, 2.6), (−0.6, 0.6).
    right = mirror_joint(Joint("l", "X8-9", -1.9, -2.6, 0.5, -0.6, 0.5), "r")
    assert (right.default, right.low, right.high, right.d_low, right.d_high) == (
        1.9,
        -0.5,
        2.6,
        -0.5,
        0.6,
    )


def test_left_right_mirror_symmetry():
    # The default pose is mirror-symmetric: every right foot point is a left one with y negated.
    for name in ("daisy6", "dog", "flori"):
        c = creatures.load(name)
        d = _kinematics(c, np.array(c.spec.init_qpos))
        pts = np.array([[d.site_xpos[i] for i in f] for f in c.spec.foot_site_ids])  # [n, j, 3]
        left, right = pts[0::2], pts[1::2]  # legs come in (left, right) pairs
        mirrored = right * np.array([1.0, -1.0, 1.0])
        assert np.allclose(
            np.sort(left.reshape(-1, 3), axis=0),
            np.sort(mirrored.reshape(-1, 3), axis=0),
            atol=1e-6,
        )


def test_cli_table(capsys):
    assert cli.main([]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split() == [
        "name",
        "legs",
        "act_dim",
        "feet",
        "points_per_foot",
        "mass_kg",
        "obs_dim",
    ]
    assert len(lines) == 1 + len(creatures.names())
    assert lines[1].split()[:3] == ["daisy6", "6", "18"]


def test_render_cli_unknown_creature(capsys, tmp_path):
    from hebijax import render

    assert render.main(["--creature", "spider", "--out", str(tmp_path / "x.png")]) == 2
    assert "known creatures" in capsys.readouterr().err


def _push(name, vx=0.5, settle=200, steps=200):
    """CPU MuJoCo: settle under a PD hold, give the torso vx (m/s), roll on for `steps` (0.5 s)."""
    c = creatures.load(name)
    m, s = c.mj_model, c.spec
    d = mujoco.MjData(m)
    d.qpos[:] = s.init_qpos
    alpha, qa, va = np.array(s.default_pose), list(s.joint_qpos_adr), list(s.joint_dof_adr)
    wheels = list(s.wheel_qpos_adr)
    for t in range(settle + steps):
        if t == settle:
            d.qvel[0] = vx
            x0, w0 = d.qpos[0], d.qpos[wheels].copy()
        d.ctrl[:] = PD_KP * (alpha - d.qpos[qa]) - PD_KD * d.qvel[va]
        mujoco.mj_step(m, d)
    return d.qpos[0] - x0, d.qvel[0], d.qpos[wheels] - w0


def test_passive_skates_roll_without_slipping():
    dx, vx, turned = _push("flori_skates")
    # Rolling: each wheel turns by dx / r (r = 0.035 m), e.g. 0.23 m → 6.7 rad.
    assert dx > 0.15
    np.testing.assert_allclose(turned * 0.035, dx, rtol=0.05)
    # Plates slide and stop; skates keep most of their speed.
    _, vx_plate, _ = _push("flori")
    assert vx > 0.35 and vx > 3 * abs(vx_plate)


def test_part_files_carry_hebi_numbers():
    # HEBI.md §1.2 / §4: X8 output 0.045 m along z, X5 0.031 m; heavy bracket (0, −0.0225, 0.055).
    def model(name):
        return mujoco.MjModel.from_xml_string(partsxml.all_parts_xml()[name])

    for name, mass, offset in (
        ("X8-16", 0.5, 0.045),
        ("X8-9", 0.48, 0.045),
        ("X5-4", 0.335, 0.031),
    ):
        m = model(name)
        assert m.body_mass[1] == pytest.approx(mass)
        assert np.allclose(m.site_pos[m.site("output").id], [0, 0, offset])
    m = model("X5HeavyLeftInside")
    assert m.body_mass[1] == pytest.approx(0.215)
    assert np.allclose(m.site_pos[m.site("output").id], [0, -0.0225, 0.055])
    m = model("tube")  # 0.325 m, twist π: 0.402 kg, output (0.325, 0, 0)
    assert m.body_mass[1] == pytest.approx(0.402)
    assert np.allclose(m.site_pos[m.site("output").id], [0.325, 0, 0], atol=1e-9)
    m = model("plate_foot")
    assert m.nsite == 2 + 8 and m.body_mass[1] == pytest.approx(0.30)

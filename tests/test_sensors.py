"""Checks of hebijax.sensors: attitude maths by hand, estimates against CPU MuJoCo kinematics."""

import functools
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from hebijax import creatures, sensors


def _euler_quat(roll, pitch, yaw):
    """Quaternion (w, x, y, z) of Rz(yaw)·Ry(pitch)·Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr,
        ]
    )


def test_roll_pitch_from_up_by_hand():
    # roll 0.3, pitch -0.2: up = (-sin(-0.2), cos(-0.2)·sin 0.3, cos(-0.2)·cos 0.3)
    #                          = (0.198669, 0.289629, 0.936293)
    up = jnp.array([0.198669, 0.289629, 0.936293])
    roll, pitch = sensors.roll_pitch_from_up(up)
    assert float(roll) == pytest.approx(0.3, abs=1e-5)
    assert float(pitch) == pytest.approx(-0.2, abs=1e-5)


def test_yaw_free_rotation_by_hand():
    # Ry(pi/2)·Rx(0) maps x to -z and z to x
    r = np.asarray(sensors.yaw_free_rotation(jnp.array(0.0), jnp.array(math.pi / 2)))
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 0, -1], atol=1e-6)
    np.testing.assert_allclose(r @ [0, 0, 1], [1, 0, 0], atol=1e-6)
    # Rx(pi/2) maps y to z
    r = np.asarray(sensors.yaw_free_rotation(jnp.array(math.pi / 2), jnp.array(0.0)))
    np.testing.assert_allclose(r @ [0, 1, 0], [0, 0, 1], atol=1e-6)


def test_noise_config_validated():
    with pytest.raises(ValueError, match="SensorNoise.gyro"):
        sensors.SensorNoise(gyro=-1.0)
    assert not sensors.SensorNoise().enabled
    assert sensors.SensorNoise(accel=0.1).enabled


@pytest.fixture(scope="module")
def daisy4():
    return creatures.load("daisy4")


ROLL, PITCH, YAW = 0.25, -0.18, 2.3
OMEGA_LOCAL = np.array([0.4, -0.7, 1.1])  # free-joint angular velocity (torso frame), rad/s
V_ROOT = np.array([0.5, -0.2, 0.1])  # free-joint linear velocity (world frame), m/s


@pytest.fixture(scope="module")
def tilted(daisy4):
    """A tilted, yawed, rotating pose with random joint angles; MJX and CPU MuJoCo kinematics."""
    spec, m = daisy4.spec, daisy4.mj_model
    rng = np.random.default_rng(0)
    qpos = np.array(spec.init_qpos)
    root = spec.root_qpos_adr
    qpos[root : root + 3] = [0.3, -1.2, 0.5]
    qpos[root + 3 : root + 7] = _euler_quat(ROLL, PITCH, YAW)
    adr = np.asarray(spec.joint_qpos_adr)
    qpos[adr] = qpos[adr] + rng.uniform(-0.3, 0.3, adr.size)
    qvel = np.zeros(m.nv)
    qvel[3:6] = OMEGA_LOCAL
    qvel[:3] = V_ROOT
    qvel[6:] = rng.uniform(-0.5, 0.5, m.nv - 6)
    cpu = mujoco.MjData(m)
    cpu.qpos[:], cpu.qvel[:] = qpos, qvel
    mujoco.mj_forward(m, cpu)
    lay = sensors.layout(daisy4)

    @jax.jit
    def run(qpos, qvel):
        model = daisy4.mjx_model
        data = mjx.make_data(m).replace(qpos=qpos, qvel=qvel)
        data = mjx.com_vel(model, mjx.com_pos(model, mjx.kinematics(model, data)))
        imu = sensors.read_imu(lay, model, data, jnp.zeros((spec.act_dim, 3)), 0.025)
        still = sensors.read_imu(lay, model, data, imu.velocity, 0.025)
        readings = (qpos[adr], qpos[lay.wheel_qpos_adr])
        est = sensors.estimate(lay, model, data, imu, *readings)
        exact = sensors.estimate(lay, model, data, imu, *readings, exact_encoders=True)
        return est, exact, imu, still, sensors.true_feet_in_yaw_frame(lay, data)

    q, v = jnp.asarray(qpos, jnp.float32), jnp.asarray(qvel, jnp.float32)
    est, exact, imu, still, true_feet = run(q, v)
    return {
        "cpu": cpu,
        "est": est,
        "exact": exact,
        "imu": imu,
        "still": still,
        "true_feet": true_feet,
        "lay": lay,
    }


def test_exact_encoder_feet_equal_forward_kinematics(tilted):
    """Noise-free encoders: the feet from the state's own kinematics are the FK feet (tilted,
    yawed, moved root), so the env may skip the second kinematics pass."""
    est, exact = tilted["est"], tilted["exact"]
    assert np.abs(np.asarray(est.feet)).max() > 0.05  # feet are tens of cm from the torso
    np.testing.assert_allclose(exact.feet, est.feet, atol=1e-5)
    assert float(exact.roll) == float(est.roll) and float(exact.pitch) == float(est.pitch)


def test_roll_pitch_estimate_matches_true_angles(tilted):
    est = tilted["est"]
    assert float(est.roll) == pytest.approx(ROLL, abs=1e-3)
    assert float(est.pitch) == pytest.approx(PITCH, abs=1e-3)
    # float32 kinematics: in fact much tighter than the 1e-3 rad requirement
    assert abs(float(est.roll) - ROLL) < 1e-5 and abs(float(est.pitch) - PITCH) < 1e-5


def test_torso_gyro_equals_body_rate(tilted):
    # the free joint's angular velocity is expressed in the torso frame
    np.testing.assert_allclose(tilted["est"].gyro, OMEGA_LOCAL, atol=1e-5)


def test_imu_velocity_and_gyro_match_mujoco(daisy4, tilted):
    """Every module (joints moving too) against CPU MuJoCo's `mj_objectVelocity`."""
    cpu, imu = tilted["cpu"], tilted["imu"]
    m = daisy4.mj_model
    for a, site in enumerate(daisy4.spec.imu_site_ids):
        world, local = np.zeros(6), np.zeros(6)
        mujoco.mj_objectVelocity(m, cpu, mujoco.mjtObj.mjOBJ_SITE, site, world, 0)
        mujoco.mj_objectVelocity(m, cpu, mujoco.mjtObj.mjOBJ_SITE, site, local, 1)
        np.testing.assert_allclose(imu.velocity[a], world[3:], atol=1e-5)
        np.testing.assert_allclose(imu.gyro[a], local[:3], atol=1e-5)


def test_feet_points_match_mujoco_sites_in_yaw_frame(daisy4, tilted):
    spec, cpu = daisy4.spec, tilted["cpu"]
    torso = cpu.site_xpos[spec.torso_site_id]
    c, s = math.cos(YAW), math.sin(YAW)
    rz_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    sites = cpu.site_xpos[np.asarray(spec.foot_site_ids)]  # [n, j, 3], CPU MuJoCo
    expected = np.einsum("ab,njb->nja", rz_t, sites - torso)
    np.testing.assert_allclose(tilted["est"].feet, expected, atol=1e-5)
    np.testing.assert_allclose(tilted["true_feet"], expected, atol=1e-5)
    # the points are really spread out: a wrong frame could not pass by accident
    assert np.ptp(expected[..., 0]) > 0.3 and np.ptp(expected[..., 1]) > 0.3


def test_accelerometer_reads_gravity_at_rest(tilted):
    still, lay = tilted["still"], tilted["lay"]
    # zero velocity change: specific force = +9.81·up, in each IMU's frame: R_iᵀ·(0, 0, 9.81)
    up_in_imu = np.asarray(still.orientation)[:, 2, :] * 9.81  # [A, 3]
    np.testing.assert_allclose(still.accel, up_in_imu, atol=1e-4)
    assert lay.torso_imus.size == 4  # the four J1 housings on Daisy4's chassis


def test_noise_is_seeded_and_off_by_default(tilted):
    imu = tilted["est"]  # noise-free estimate already checked above
    raw = tilted["still"]
    noise = sensors.SensorNoise(gyro=0.01, accel=0.1, orientation=0.01)
    a = sensors.add_imu_noise(raw, noise, jax.random.key(1))
    b = sensors.add_imu_noise(raw, noise, jax.random.key(1))
    c = sensors.add_imu_noise(raw, noise, jax.random.key(2))
    np.testing.assert_array_equal(a.gyro, b.gyro)
    assert not np.allclose(a.gyro, c.gyro)
    # std 0.01 rad/s over 12·3 samples: the sample std is within a factor 2
    assert 0.005 < float(jnp.std(a.gyro - raw.gyro)) < 0.02
    same = sensors.add_imu_noise(raw, sensors.SensorNoise(), jax.random.key(1))
    np.testing.assert_array_equal(same.gyro, raw.gyro)
    assert imu.feet.shape == (4, 1, 3)


def test_history_push_order():
    est = functools.partial(sensors.Estimate, gyro=jnp.zeros(3), feet=jnp.zeros((1, 1, 3)))
    hist = sensors.init_history(est(roll=jnp.array(1.0), pitch=jnp.array(0.0)), 2)
    hist = sensors.push_history(hist, est(roll=jnp.array(2.0), pitch=jnp.array(0.5)))
    np.testing.assert_allclose(hist.roll, [2.0, 1.0])  # index 0 newest
    np.testing.assert_allclose(hist.pitch, [0.5, 0.0])


def test_skate_rim_points_follow_wheel_angles():
    skaters = [
        n
        for n in creatures.names()
        if creatures.load(n).spec.wheel_qpos_adr  # noqa: SIM118
    ]
    if not skaters:
        pytest.skip("no skate creature in the zoo yet (hebijax.creatures)")
    cr = creatures.load(skaters[0])
    lay, spec = sensors.layout(cr), cr.spec
    q = jnp.asarray(spec.init_qpos, jnp.float32)
    data = mjx.make_data(cr.mj_model).replace(qpos=q)
    joints = q[lay.joint_qpos_adr]
    wheels = q[lay.wheel_qpos_adr]
    fk = jax.jit(functools.partial(sensors.feet_in_torso, lay, cr.mjx_model))
    base = fk(data, joints, wheels)
    turned = fk(data, joints, wheels + 0.5)
    moved = np.linalg.norm(np.asarray(turned - base), axis=-1)  # [n, j]
    assert moved.min() > 1e-3  # every rim point moves with its wheel
    # the exact-encoder path reads the same rim points from the state's own kinematics
    turned_q = q.at[lay.wheel_qpos_adr].add(0.5)
    kin = jax.jit(mjx.kinematics)(cr.mjx_model, data.replace(qpos=turned_q))
    np.testing.assert_allclose(sensors.feet_in_torso_of(lay, kin), turned, atol=1e-5)

"""Hand-computed checks of the HEBI X-series actuator model (hebijax.actuators)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax import actuators as act

DT = 0.0025


def params(models, low=-3.0, high=3.0):
    n = len(models)
    return act.make_params(models, [low] * n, [high] * n)


def test_table_tags_every_number():
    tables = [*act.FAMILY.values(), *act.MODELS.values(), act.COMMON]
    for table in tables:
        for name, entry in table.items():
            assert entry.tag[:3] in ("[S]", "[D]", "[E]"), name


def test_unknown_model_raises():
    with pytest.raises(ValueError, match="X9-9"):
        act.make_params(["X9-9"], [0.0], [1.0])
    with pytest.raises(ValueError, match="allowed"):
        act.parameter_table("T8-9")
    table = act.parameter_table("X8-16")
    assert table["spring_k"].value == 170.0 and table["kt"].value == 9.32e-3
    assert table["t_max"].value == 155.0 and table["gear_ratio"].tag.startswith("[S]")


def test_stall_torque_at_pwm_and_temperature():
    p = params(["X8-16"])
    # R(80 °C) = 3.19·(1 + 0.004·60) = 3.9556 Ω; V = min(48, 36) = 36 V; X8 Kt = 9.32e-3 N·m/A
    # τ = 0.65·1462.222·9.32e-3·36·0.3 / 3.9556 = 95.668/3.9556 = 24.185 N·m (< peak 38)
    tau, current = act.motor(p, jnp.array([0.3]), jnp.zeros(1), jnp.array([80.0]))
    assert float(tau[0]) == pytest.approx(24.185, rel=1e-4)
    assert float(act.stall_torque(p, jnp.array([0.3]), jnp.array([80.0]))[0]) == pytest.approx(
        24.185, rel=1e-4
    )
    # i = 10.8 V / 3.9556 Ω = 2.7303 A
    assert float(current[0]) == pytest.approx(2.7303, rel=1e-4)
    # At full pwm and 20 °C the unclipped 100.0 N·m is clipped to the 38 N·m HEBI peak.
    tau_full, _ = act.motor(p, jnp.ones(1), jnp.zeros(1), jnp.array([20.0]))
    assert float(tau_full[0]) == pytest.approx(38.0, rel=1e-5)
    # X5 keeps Kt = 6.26e-3: X5-9 at pwm 0.2, 20 °C: 0.65·1742.22·6.26e-3·36·0.2/9.99 = 5.1090
    p5 = params(["X5-9"])
    tau5, _ = act.motor(p5, jnp.array([0.2]), jnp.zeros(1), jnp.array([20.0]))
    assert float(tau5[0]) == pytest.approx(5.1090, rel=1e-4)


def test_no_load_speed_and_torque_speed_curve():
    p = params(["X8-9"])
    # ke = (30/π)/1360 = 7.0215e-3 V·s/rad; ω0 = 36/(7.0215e-3·762.22) = 36/5.35193 = 6.7266 rad/s
    assert float(act.no_load_speed(p, jnp.ones(1))[0]) == pytest.approx(6.7266, rel=1e-4)
    # pwm 0.2 gives ω0 = 1.34532 rad/s (below the 3.142 rad/s limit): zero torque there,
    # half the stall torque at half that speed (linear curve).
    w0 = 0.2 * 6.7266
    tau0, _ = act.motor(p, jnp.array([0.2]), jnp.array([w0]), jnp.array([20.0]))
    tau_half, _ = act.motor(p, jnp.array([0.2]), jnp.array([w0 / 2]), jnp.array([20.0]))
    stall = 0.65 * 762.22 * 9.32e-3 * 36 * 0.2 / 3.19  # 10.422 N·m
    assert abs(float(tau0[0])) < 1e-3
    assert float(tau_half[0]) == pytest.approx(stall / 2, rel=1e-3)


def test_velocity_limit_fades_driving_torque():
    p = params(["X8-9"])
    # 3.142 rad/s limit, 10 % band: beyond 1.1·3.142 = 3.4562 rad/s no driving torque is left,
    # while braking torque (pwm opposing motion) is not faded.
    tau, _ = act.motor(p, jnp.ones(1), jnp.array([3.46]), jnp.array([20.0]))
    assert abs(float(tau[0])) < 1e-6
    brake, _ = act.motor(p, -jnp.ones(1), jnp.array([3.4562]), jnp.array([20.0]))
    assert float(brake[0]) == pytest.approx(-20.0)  # unclipped -(52.1 + back-EMF) → peak -20


def test_filter_output_after_constant_command():
    p = params(["X8-9", "X8-16"])
    alpha = jnp.array([0.2, -0.4])
    state = act.init_state(p, alpha, alpha)
    target = jnp.array([0.7, 0.1])
    state, _ = act.push_setpoint(p, state, target)
    state, _ = act.push_setpoint(p, state, target)
    # after 2 of 5: (3·0.2 + 2·0.7)/5 = 0.4 and (3·(-0.4) + 2·0.1)/5 = -0.2
    np.testing.assert_allclose(act.filter_output(state), [0.4, -0.2], atol=1e-6)
    for _ in range(3):
        state, _ = act.push_setpoint(p, state, target)
    np.testing.assert_allclose(act.filter_output(state), target, atol=1e-6)
    np.testing.assert_allclose(state.setpoints, np.tile(target[:, None], (1, 5)), atol=1e-7)


def test_nan_setpoint_holds_and_limits_clip():
    p = params(["X8-9", "X8-9"], low=-1.0, high=1.0)
    state = act.init_state(p, jnp.array([0.3, 0.3]), jnp.zeros(2))
    state, bad = act.push_setpoint(p, state, jnp.array([jnp.nan, 5.0]))
    np.testing.assert_array_equal(bad, [True, False])
    # NaN repeats 0.3; 5.0 is clipped to the 1.0 limit
    np.testing.assert_allclose(state.setpoints[:, -1], [0.3, 1.0])


def test_thermal_steady_state_for_constant_power():
    p = params(["X8-9", "X5-4"])
    power = jnp.array([10.0, 5.0])
    # X8: 32 + 10·(2.256 + 1 + 4) = 104.56 °C; X5: 32 + 5·(4.626 + 1 + 8) = 100.13 °C
    expected = act.thermal_steady_state(p, power)[:, 0]
    np.testing.assert_allclose(expected, [104.56, 100.13], atol=1e-4)
    state = act.init_state(p, jnp.zeros(2), jnp.zeros(2))

    def body(s, _):
        return act.thermal_step(p, s, power, 1.0), None

    # 120 000 s ≈ 12 body time constants (10 100 s): residual ≈ e^-12 · 70 K ≈ 4e-4 K, but float32
    # stalls the body node within ulp·τ_b/dt ≈ 7.6e-6 K · 1e4 s / 1 s ≈ 0.08 K of steady state
    state, _ = jax.lax.scan(body, state, None, length=120_000)
    np.testing.assert_allclose(state.t_winding, [104.56, 100.13], atol=0.1)
    # body: 32 + 10·4 = 72 and 32 + 5·8 = 72
    np.testing.assert_allclose(state.t_body, [72.0, 72.0], atol=0.1)
    # the steady state is an exact fixed point of the discrete update
    steady = act.thermal_steady_state(p, power)
    fixed = state.replace(t_winding=steady[:, 0], t_housing=steady[:, 1], t_body=steady[:, 2])
    again = act.thermal_step(p, fixed, power, 1.0)
    np.testing.assert_allclose(again.t_winding, steady[:, 0], atol=1e-4)


def test_derating_factor_near_limit():
    p = params(["X8-9"] * 5)
    t = jnp.array([100.0, 145.0, 153.0, 154.5, 160.0])
    # 1 - 1/55 = 0.981818, 1 - 1/10 = 0.9, 1 - 1/2 = 0.5, 1/0.5 > 1 → 0, above the limit → 0
    np.testing.assert_allclose(act.derating(p, t), [0.981818, 0.9, 0.5, 0.0, 0.0], atol=1e-5)


def test_position_and_effort_loops():
    p = params(["X8-9", "X8-16"], low=-1.0, high=1.0)
    q = jnp.array([0.0, 0.0])
    # kp·(p̄ - q): 15·0.5 = 7.5 (inside ±10); 30·1.0 = 30 → clamp 20
    tau = act.position_loop(p, jnp.array([0.5, 1.0]), q, q)
    np.testing.assert_allclose(tau, [7.5, 20.0])
    # beyond the upper limit by 0.1: -15·0.1 + DampedSpring -5·15·0.1 = -1.5 - 7.5 = -9.0
    tau = act.position_loop(p, jnp.array([1.0, 1.0]), jnp.array([1.1, 0.0]), q)
    assert float(tau[0]) == pytest.approx(-9.0, rel=1e-5)
    # effort loop at equilibrium: pwm = τ*/G20, G20 = 0.65·762.22·9.32e-3·36/3.19 = 52.110
    pwm = act.effort_loop(p, jnp.array([7.0, 0.0]), jnp.array([7.0, 1.0]))
    # second joint: 0/G + 0.1·(0 - 1) = -0.1
    np.testing.assert_allclose(pwm, [7.0 / 52.110, -0.1], rtol=1e-4)


def test_deflection_sign_convention():
    p = params(["X8-16"])
    state = act.init_state(p, jnp.zeros(1), jnp.zeros(1)).replace(gear_pos=jnp.array([0.1]))
    q = jnp.zeros(1)
    _, out = act.substep(p, state, q, q, DT, n_internal=1)
    # gear side ahead by 0.1 rad pushes the joint: effort = 170·0.1 = +17 N·m;
    # δ = q - θ_g = -0.1, so effort = -k·δ (HEBI)
    assert float(out.effort[0]) == pytest.approx(17.0, rel=1e-5)
    assert float(act.deflection(state, q)[0]) == pytest.approx(-0.1)
    assert float(-p.spring_k[0] * act.deflection(state, q)[0]) == pytest.approx(17.0, rel=1e-5)


def _hold(p, setpoint, seconds):
    """Locked output (q = q̇ = 0), 10 substeps per 25 ms control step, body node once per step."""
    state = act.init_state(p, setpoint, jnp.zeros_like(setpoint))
    z = jnp.zeros_like(setpoint)

    def sub(s, _):
        s, out = act.substep(p, s, z, z, DT)
        return s, out.effort

    def control(s, _):
        s, effort = jax.lax.scan(sub, s, None, length=10)
        s = act.thermal_slow_step(p, s, 10 * DT)
        return s, (effort[-1], s.t_winding)

    _, (effort, t_w) = jax.lax.scan(control, state, None, length=int(seconds / (10 * DT)))
    return np.asarray(effort), np.asarray(t_w)


def test_locked_joint_heats_and_is_derated():
    # X8-16 with the 2025 gains' ±40 N·m position clamp (HEBI.md §2.2): hold 26 N·m
    # (30 N·m/rad · 0.8667 rad) against a locked output for 5 minutes. (With the kit's ±20 N·m
    # clamp the X8-16 is below its continuous rating and never reaches the limit in minutes.)
    p = params(["X8-16"]).replace(pos_clamp=jnp.array([40.0]))
    setpoint = jnp.array([26.0 / 30.0])
    effort, t_w = _hold(p, setpoint, 300.0)
    no_derate, t_free = _hold(p.replace(t_max=jnp.array([1000.0])), setpoint, 300.0)
    at = lambda s: int(s / (10 * DT)) - 1  # noqa: E731
    assert t_w[at(1)] < t_w[at(10)] < t_w[at(60)] < t_w[at(120)]
    assert 25.0 < effort[at(1)] < 26.0  # P-only effort loop: small error as R(T) rises
    assert t_w.max() < 155.0 and t_w[at(300)] > 153.0  # held just below the 155 °C limit
    assert t_free[at(300)] > 158.0  # without the safety controller it overheats
    assert effort[at(300)] < no_derate[at(300)] - 0.3  # derated output
    assert np.all(np.isfinite(effort))


def test_step_response_converges_with_internal_steps():
    models = ["X5-1", "X5-4", "X5-9", "X8-3", "X8-9", "X8-16"]
    p = params(models)
    inertia = jnp.array([0.003, 0.01, 0.03, 0.01, 0.05, 0.1])  # kg·m², joint-side load

    def run(n_internal):
        state = act.init_state(p, jnp.full(6, 0.3), jnp.zeros(6))

        def body(c, _):
            s, q, qd = c
            s, out = act.substep(p, s, q, qd, DT, n_internal)
            qd = qd + DT * out.effort / inertia
            return (s, q + DT * qd, qd), q

        _, qs = jax.lax.scan(body, (state, jnp.zeros(6), jnp.zeros(6)), None, length=800)
        return np.asarray(qs)

    ref, fine = run(100), run(5)
    assert np.abs(fine - ref).max() < 3e-3  # rad, on a 0.3 rad step
    np.testing.assert_allclose(ref[-1], 0.3, atol=1e-3)  # settles at the set point in 2 s
    assert math.isfinite(float(np.abs(ref).max()))

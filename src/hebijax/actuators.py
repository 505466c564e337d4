"""HEBI X-series series-elastic actuator module as pure JAX functions (Hafner et al., CoRL 2020).

Shape letters: A actuated joints (every function is elementwise over A), W = 5 filter window (ν).

Signal chain per joint, one physics substep of `dt` (MJCF timestep 2.5 ms; the env calls
`substep` 10 times per 25 ms control step):

1. Set-point filter (paper, appendix "Action and Observation Details"): the action d ∈ [δmin, δmax]
   becomes p̂ = α + d; the last ν = 5 set points are kept (the observed filter state) and their
   mean is sent to the module (`push_setpoint`, once per control step). A NaN/inf entry repeats the
   joint's previous set point, i.e. the joint holds (HEBI ignores a NaN command field).
2. Firmware control strategy 4 with a position command only (velocity and effort commands are
   NaN, so they contribute nothing; HEBI.md §2.1): τ* = clip(kp·(p̄ − q), ±clamp) (the kit-era
   Daisy position gains, HEBI.md §2.2), plus a damped virtual spring outside the position limits
   (HEBI's `DampedSpring` limit strategy, §2.3); then the effort loop
   pwm = τ*/G₂₀ + kp_e·(τ* − τ_fbk), G₂₀ = η·N·Kt·V/R₂₀ being its feed-forward scale (the
   corrected R/(η N Kt V) of §2.1); clip to ±1 and to the thermal derating bound.
3. Motor (HEBI.md §1.3, the consistent form): i = (V·pwm − ke·N·ω_g)/R(T_w),
   R(T) = R₂₀·(1 + 0.004·(T − 20)), ke = (30/π)/Kv; i is clipped to the current of the HEBI peak
   torque, and torque in the direction of motion fades out above the HEBI velocity limit;
   τ_m = η·N·Kt·i at the gear output. V = min(V_bus, 36 V) (firmware cap, §1.1). Kt is 6.26 mNm/A
   for X5 and 9.32 mNm/A for X8 (HEBI's X8 feed-forward constant; it alone reproduces the sourced
   X8-9 continuous rating, HEBI.md §3).
4. Series elastic element (§1.4) between gear output (angle θ_g, speed ω_g) and joint (q, q̇):
   effort τ = k·(θ_g − q) + c·(ω_g − q̇) drives the MuJoCo hinge. HEBI's convention
   effort = −k·deflection holds with deflection δ = q − θ_g (output minus gear side).
5. Thermal (§3): winding → housing → body → ambient (32 °C), P = i²·R(T_w), explicit Euler;
   derating max_pwm = 1 − λ/(T_max − T_w) (0 within λ = 1 K of T_max = 155 °C).

Choice of the elastic element and its time step (numbers in benchmarks/NOTES.md). The gear side
(θ_g, ω_g) is an integrated actuator state, not a second MuJoCo hinge: a spring hinge doubles nv
and halves MJX speed (design/MEASURED.md), this keeps nv. Its dynamics
J_r·ω̇_g = τ_m − τ − b_g·ω_g, with J_r = J_rotor·N² (HEBI.md §1.3 [E]), are closed through the
effort loop, which multiplies the spring stiffness by (1 + kp_e·G): the gear-side natural frequency
is ω_n = sqrt(k·(1 + kp_e·G)/J_r) = 47 rad/s (X8-16), 52 (X8-9), 42 (X5-9), 67 (X5-4), 98 (X8-3),
141 rad/s (X5-1). At 2.5 ms, ω_n·dt reaches 0.35 (X5-1); semi-implicit Euler is stable below 2
but its phase error is ~ω_n·dt/2, so `substep` integrates the gear side with `n_internal`
(default 5) internal steps of 0.5 ms (ω_n·h ≤ 0.07), with q extrapolated linearly over the
substep, and hands MuJoCo the mean spring effort of the substep. Back-EMF damping
b = η·N²·Kt·ke/R (28.5 N·m·s/rad for X8-16) gives gear-side time constants J_r/b of 30-41 ms,
far slower than the step.

Thermal time step. Winding and housing advance every substep (the winding node, τ ≈ 1.4 s, rises
up to P·dt/C_w ≈ 0.2 K per 2.5 ms at 55 W, which keeps the derating law smooth; per 25 ms it would
jump 2 K, wider than the ~1.4 K band in which derating bites). The body node (τ = 10 000 s) advances
once per control step with the heat accumulated from the housing: at 10 W it gains only
P·dt/C_b ≈ 1e-4 K per 25 ms, and per 2.5 ms substep increments (1e-5 K) would be rounded in
float32 (ulp 3.8e-6 K at 40 °C) with a systematic bias of up to ~20 %; per control step the bias
is < 2 %. Within ~ulp·τ_b/dt of its steady state the body node stalls in float32, which matters
only for hours of continuous simulated heating.
"""

import math
import typing

import jax
import jax.numpy as jnp
from flax import struct

FILTER_WINDOW = 5  # ν, paper appendix "Action and Observation Details"


class Sourced(typing.NamedTuple):
    """One HEBI number with its HEBI.md source tag: [S] sourced, [D] derived, [E] estimated."""

    value: float
    tag: str


S = Sourced
_SIM = "[S] HEBI.md §1.3 (SIM joint.cpp)"
_THERM = "[S] HEBI.md §3 (SIM temperature_model)"
# HEBI.md §1.2's URDF damping/friction already sit on the MuJoCo hinge (creatures.parts).
_NODAMP = "[E] 0: gear friction is the hinge damping/frictionloss of the MJCF [S HEBI.md §1.2]"

# Per-family motor and thermal constants (HEBI.md §1.3, §2.2, §3).
FAMILY: dict[str, dict[str, Sourced]] = {
    "X5": {
        "kv_rpm_per_v": S(1530.0, _SIM),
        "r_terminal_20c": S(9.99, _SIM),
        "kt": S(6.26e-3, _SIM + " torque equation Kt"),
        "eta": S(0.65, _SIM),
        "r_wh": S(4.626, _THERM),
        "r_hb": S(1.0, _THERM),
        "r_be": S(8.0, _THERM),
        "c_w": S(0.3669, _THERM),
        "c_h": S(16.60, _THERM),
        "c_b": S(1250.0, _THERM),
        "eff_kp": S(0.25, "[S] HEBI.md §2.2 arm-kit gains A-2085-06 (X5 effort kp)"),
        "gear_damping": S(0.0, _NODAMP),
    },
    "X8": {
        "kv_rpm_per_v": S(1360.0, _SIM),
        "r_terminal_20c": S(3.19, _SIM),
        # SIM's effort feed-forward Kt for X8, not its torque-equation 6.26 mNm/A: only 9.32
        # reproduces the DOCS continuous rating (HEBI.md §3 [D]: X8-9 8.6 vs 9 N·m [S]).
        "kt": S(9.32e-3, _SIM + " X8 effort feed-forward Kt"),
        "eta": S(0.65, _SIM),
        "r_wh": S(2.256, _THERM),
        "r_hb": S(1.0, _THERM),
        "r_be": S(4.0, _THERM),
        "c_w": S(0.6383, _THERM),
        "c_h": S(24.12, _THERM),
        "c_b": S(2500.0, _THERM),
        "eff_kp": S(0.1, "[S] HEBI.md §2.2 Daisy kit gains18 (effort kp)"),
        "gear_damping": S(0.0, _NODAMP),
    },
}

_GEAR = "[S] HEBI.md §1.1 (SIM/GZ GEAR_RATIO)"
_PEAK = "[S] HEBI.md §1.1 (HD URDF effort)"
_VMAX = "[S] HEBI.md §1.1 (HD URDF velocity)"
_ROTOR = "[E] HEBI.md §1.3 (J_rotor·N², J_rotor 1e-7 X5 / 4e-7 X8)"
_SPRING = "[E] HEBI.md §1.4 (pre-2019 linear springs, 70-170 N·m/rad)"
_KIT = "[S] HEBI.md §2.2 Daisy kit gains18 (2018)"
_SIM4 = "[S] HEBI.md §2.2 SIM strategy-4 default"
_HALF = "[E] half the peak torque, as the Daisy kit clamps"

# Per-model numbers (HEBI.md §1.1-§2.2).
MODELS: dict[str, dict[str, Sourced]] = {
    "X5-1": {
        "gear_ratio": S(272.22, _GEAR),
        "peak_torque": S(2.5, _PEAK),
        "max_speed": S(9.425, _VMAX),
        "rotor_inertia": S(0.007, _ROTOR),
        "spring_k": S(70.0, _SPRING),
        "pos_kp": S(5.0, _SIM4),
        "pos_clamp": S(1.25, _HALF),
    },
    "X5-4": {
        "gear_ratio": S(762.22, _GEAR),
        "peak_torque": S(7.0, _PEAK),
        "max_speed": S(3.351, _VMAX),
        "rotor_inertia": S(0.06, _ROTOR),
        "spring_k": S(70.0, _SPRING),
        "pos_kp": S(10.0, _SIM4),
        "pos_clamp": S(3.5, _HALF),
    },
    "X5-9": {
        "gear_ratio": S(1742.22, _GEAR),
        "peak_torque": S(13.0, _PEAK),
        "max_speed": S(1.466, _VMAX),
        "rotor_inertia": S(0.30, _ROTOR),
        "spring_k": S(70.0, _SPRING),
        "pos_kp": S(15.0, _SIM4),
        "pos_clamp": S(6.5, _HALF),
    },
    "X8-3": {
        "gear_ratio": S(272.22, _GEAR),
        "peak_torque": S(7.0, _PEAK),
        "max_speed": S(8.796, _VMAX),
        "rotor_inertia": S(0.03, _ROTOR),
        "spring_k": S(100.0, _SPRING),
        "pos_kp": S(3.0, _SIM4),
        "pos_clamp": S(3.5, _HALF),
    },
    "X8-9": {
        "gear_ratio": S(762.22, _GEAR),
        "peak_torque": S(20.0, _PEAK),
        "max_speed": S(3.142, _VMAX),
        "rotor_inertia": S(0.23, _ROTOR),
        "spring_k": S(100.0, _SPRING + "; HEBI.md §1.4 [D] uses 100 for X8-9"),
        "pos_kp": S(15.0, _KIT),
        "pos_clamp": S(10.0, _KIT),
    },
    "X8-16": {
        "gear_ratio": S(1462.222, _GEAR),
        "peak_torque": S(38.0, _PEAK),
        "max_speed": S(1.571, _VMAX),
        "rotor_inertia": S(0.86, _ROTOR),
        "spring_k": S(170.0, _SPRING + "; HEBI.md §1.4 [D] uses 170 for X8-16"),
        "pos_kp": S(30.0, _KIT),
        "pos_clamp": S(20.0, _KIT),
    },
}

# Numbers shared by every model.
COMMON: dict[str, Sourced] = {
    "v_bus": S(48.0, "[S] HEBI.md §1.3 (supply voltage used by SIM)"),
    "v_cap": S(36.0, "[S] HEBI.md §1.1 DOCS (performance capped at the 36 V equivalent)"),
    "alpha_r": S(0.004, "[S] HEBI.md §1.3 (copper, reference 20 °C)"),
    "t_env": S(32.0, _THERM + " environment"),
    "t_init_winding": S(34.0, _THERM + " initial T_w"),
    "t_init_housing": S(34.0, _THERM + " initial T_h"),
    "t_init_body": S(32.0, _THERM + " initial T_b"),
    "t_max": S(155.0, "[S] HEBI.md §3 (TemperatureSafetyController(155))"),
    "derate_lambda": S(1.0, "[S] HEBI.md §3 (λ = 1 K)"),
    "spring_damping": S(0.5, "[E] small spring damping, N·m·s/rad (hysteresis, HEBI.md §1.4)"),
    "speed_band": S(0.1, "[E] torque fades over 10 % above the velocity limit"),
    "limit_kp_factor": S(5.0, "[E] DampedSpring limit stiffness = 5 × position kp"),
    "limit_kd": S(1.0, "[E] DampedSpring limit damping, N·m·s/rad"),
}

HEBI_MODELS = tuple(MODELS)


def parameter_table(model: str) -> dict[str, Sourced]:
    """Every number used for one HEBI model (model, family and common entries), with its tag."""
    if model not in MODELS:
        raise ValueError(f"model {model!r} unknown; allowed {HEBI_MODELS}")
    return {**COMMON, **FAMILY[model[:2]], **MODELS[model]}


@struct.dataclass
class ActuatorParams:
    """Per-joint parameters, every field [A] float32 (a pytree: randomisation scales them)."""

    gear_ratio: jax.Array
    kt: jax.Array  # N·m/A, motor side
    ke: jax.Array  # V·s/rad, motor side = (30/π)/Kv
    r_20c: jax.Array  # Ω
    alpha_r: jax.Array  # 1/K
    eta: jax.Array
    voltage: jax.Array  # V, effective full-scale voltage min(V_bus, V_cap)
    rotor_inertia: jax.Array  # kg·m², reflected to the output
    gear_damping: jax.Array  # N·m·s/rad
    spring_k: jax.Array  # N·m/rad
    spring_damping: jax.Array  # N·m·s/rad
    peak_torque: jax.Array  # N·m
    max_speed: jax.Array  # rad/s
    speed_band: jax.Array  # fraction of max_speed
    pos_kp: jax.Array  # N·m/rad
    pos_clamp: jax.Array  # N·m
    eff_kp: jax.Array  # pwm/(N·m)
    limit_low: jax.Array  # rad
    limit_high: jax.Array  # rad
    limit_kp: jax.Array  # N·m/rad
    limit_kd: jax.Array  # N·m·s/rad
    r_wh: jax.Array  # K/W
    r_hb: jax.Array
    r_be: jax.Array
    c_w: jax.Array  # J/K
    c_h: jax.Array
    c_b: jax.Array
    t_env: jax.Array  # °C
    t_max: jax.Array
    derate_lambda: jax.Array  # K


@struct.dataclass
class ActuatorState:
    """Per-joint state: set-point window [A, W], gear side [A], temperatures [A] (°C)."""

    setpoints: jax.Array  # [A, W] newest last
    gear_pos: jax.Array  # [A] θ_g, rad (output-referenced)
    gear_vel: jax.Array  # [A] ω_g, rad/s
    t_winding: jax.Array  # [A]
    t_housing: jax.Array  # [A]
    t_body: jax.Array  # [A]
    body_heat: jax.Array  # [A] J into the body node since the last `thermal_slow_step`


def _model_value(model: str, name: str) -> float:
    if name in MODELS[model]:
        return MODELS[model][name].value
    if name in FAMILY[model[:2]]:
        return FAMILY[model[:2]][name].value
    return COMMON[name].value


def make_params(
    hebi_models: typing.Sequence[str],
    limit_low: typing.Sequence[float],
    limit_high: typing.Sequence[float],
) -> ActuatorParams:
    """Parameters [A] for the given HEBI model names and absolute position limits (rad)."""
    bad = [m for m in hebi_models if m not in MODELS]
    if bad:
        raise ValueError(f"hebi_models: unknown {bad}; allowed {HEBI_MODELS}")
    if not len(hebi_models) == len(limit_low) == len(limit_high):
        raise ValueError("hebi_models, limit_low and limit_high must have the same length")

    def col(name: str) -> jax.Array:
        return jnp.asarray([_model_value(m, name) for m in hebi_models], jnp.float32)

    ones = jnp.ones(len(hebi_models), jnp.float32)
    v_eff = min(COMMON["v_bus"].value, COMMON["v_cap"].value)
    return ActuatorParams(
        gear_ratio=col("gear_ratio"),
        kt=col("kt"),
        ke=(30.0 / math.pi) / col("kv_rpm_per_v"),
        r_20c=col("r_terminal_20c"),
        alpha_r=col("alpha_r"),
        eta=col("eta"),
        voltage=v_eff * ones,
        rotor_inertia=col("rotor_inertia"),
        gear_damping=col("gear_damping"),
        spring_k=col("spring_k"),
        spring_damping=col("spring_damping"),
        peak_torque=col("peak_torque"),
        max_speed=col("max_speed"),
        speed_band=col("speed_band"),
        pos_kp=col("pos_kp"),
        pos_clamp=col("pos_clamp"),
        eff_kp=col("eff_kp"),
        limit_low=jnp.asarray(limit_low, jnp.float32),
        limit_high=jnp.asarray(limit_high, jnp.float32),
        limit_kp=col("limit_kp_factor") * col("pos_kp"),
        limit_kd=col("limit_kd"),
        r_wh=col("r_wh"),
        r_hb=col("r_hb"),
        r_be=col("r_be"),
        c_w=col("c_w"),
        c_h=col("c_h"),
        c_b=col("c_b"),
        t_env=col("t_env"),
        t_max=col("t_max"),
        derate_lambda=col("derate_lambda"),
    )


def init_state(params: ActuatorParams, setpoint: jax.Array, q: jax.Array) -> ActuatorState:
    """Filter filled with `setpoint` [A]; unloaded spring at joint angle q [A]; HEBI temps."""
    a = params.gear_ratio.shape[0]
    ones = jnp.ones(a, jnp.float32)
    return ActuatorState(
        setpoints=jnp.broadcast_to(setpoint[:, None], (a, FILTER_WINDOW)).astype(jnp.float32),
        gear_pos=jnp.asarray(q, jnp.float32),
        gear_vel=jnp.zeros(a, jnp.float32),
        t_winding=COMMON["t_init_winding"].value * ones,
        t_housing=COMMON["t_init_housing"].value * ones,
        t_body=COMMON["t_init_body"].value * ones,
        body_heat=jnp.zeros(a, jnp.float32),
    )


def push_setpoint(
    params: ActuatorParams, state: ActuatorState, setpoint: jax.Array
) -> tuple[ActuatorState, jax.Array]:
    """Slide the ν-window by one control step (paper appendix). Returns (state, bad mask [A]).

    A non-finite set point repeats the previous one (the joint holds). Set points are clipped to the
    firmware position limits.
    """
    bad = ~jnp.isfinite(setpoint)  # [A]
    prev = state.setpoints[:, -1]  # [A]
    p_hat = jnp.clip(jnp.where(bad, prev, setpoint), params.limit_low, params.limit_high)
    window = jnp.concatenate([state.setpoints[:, 1:], p_hat[:, None]], axis=1)  # [A, W]
    return state.replace(setpoints=window), bad


def filter_output(state: ActuatorState) -> jax.Array:
    """Mean of the last ν set points, the command the module receives [A]."""
    return jnp.mean(state.setpoints, axis=1)


def winding_resistance(params: ActuatorParams, t_winding: jax.Array) -> jax.Array:
    """R(T) = R₂₀·(1 + α·(T − 20)) [A] (HEBI.md §1.3)."""
    return params.r_20c * (1.0 + params.alpha_r * (t_winding - 20.0))


def position_loop(params: ActuatorParams, p_cmd: jax.Array, q: jax.Array, qd: jax.Array):
    """Strategy-4 position loop τ* = clip(kp·(p̄ − q), ±clamp) + DampedSpring limit torque [A]."""
    tau = jnp.clip(params.pos_kp * (p_cmd - q), -params.pos_clamp, params.pos_clamp)
    over = q - params.limit_high  # [A] > 0 beyond the upper limit
    under = params.limit_low - q  # [A] > 0 below the lower limit
    outside = (over > 0) | (under > 0)
    spring = -params.limit_kp * jnp.maximum(over, 0.0) + params.limit_kp * jnp.maximum(under, 0.0)
    limit = jnp.where(outside, spring - params.limit_kd * qd, 0.0)
    return jnp.clip(tau + limit, -params.peak_torque, params.peak_torque)


def effort_loop(params: ActuatorParams, tau_target: jax.Array, effort: jax.Array) -> jax.Array:
    """Strategy-4 effort loop: pwm = τ*/G₂₀ + kp_e·(τ* − τ_fbk), clipped to ±1 [A]."""
    g20 = params.eta * params.gear_ratio * params.kt * params.voltage / params.r_20c
    return jnp.clip(tau_target / g20 + params.eff_kp * (tau_target - effort), -1.0, 1.0)


def derating(params: ActuatorParams, t_winding: jax.Array) -> jax.Array:
    """max_pwm = 1 − λ/(T_max − T_w), 0 within λ of T_max (HEBI.md §3) [A]."""
    margin = params.t_max - t_winding
    d = params.derate_lambda / jnp.maximum(margin, 1e-6)
    return jnp.where((margin <= 0.0) | (d > 1.0), 0.0, 1.0 - d)


def motor(
    params: ActuatorParams, pwm: jax.Array, gear_vel: jax.Array, t_winding: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """Gear-output torque and winding current [A] for a duty cycle at gear speed ω_g.

    i = (V·pwm − ke·N·ω_g)/R(T), clipped to the peak torque's current and faded above the velocity
    limit in the direction of motion; τ = η·N·Kt·i.
    """
    torque_per_amp = params.eta * params.gear_ratio * params.kt  # [A]
    current = (
        pwm * params.voltage - params.ke * params.gear_ratio * gear_vel
    ) / winding_resistance(params, t_winding)
    i_peak = params.peak_torque / torque_per_amp
    current = jnp.clip(current, -i_peak, i_peak)
    excess = (jnp.abs(gear_vel) - params.max_speed) / (params.speed_band * params.max_speed)
    fade = jnp.clip(1.0 - excess, 0.0, 1.0)
    current = jnp.where(current * gear_vel > 0.0, current * fade, current)
    return torque_per_amp * current, current


def stall_torque(params: ActuatorParams, pwm: jax.Array, t_winding: jax.Array) -> jax.Array:
    """Unclipped torque at zero speed, η·N·Kt·V·pwm/R(T) [A]."""
    r = winding_resistance(params, t_winding)
    return params.eta * params.gear_ratio * params.kt * params.voltage * pwm / r


def no_load_speed(params: ActuatorParams, pwm: jax.Array) -> jax.Array:
    """Output speed where the motor current vanishes, V·pwm/(ke·N) [A] (rad/s)."""
    return params.voltage * pwm / (params.ke * params.gear_ratio)


def thermal_fast_step(
    params: ActuatorParams, state: ActuatorState, power: jax.Array, dt: float
) -> ActuatorState:
    """Explicit Euler step of the winding and housing nodes (HEBI.md §3) for Joule power P [A] (W).

    The body temperature is held; the heat flowing into the body is accumulated in `body_heat`.
    """
    q_wh = (state.t_winding - state.t_housing) / params.r_wh
    q_hb = (state.t_housing - state.t_body) / params.r_hb
    return state.replace(
        t_winding=state.t_winding + (power - q_wh) * dt / params.c_w,
        t_housing=state.t_housing + (q_wh - q_hb) * dt / params.c_h,
        body_heat=state.body_heat + q_hb * dt,
    )


def thermal_slow_step(params: ActuatorParams, state: ActuatorState, dt: float) -> ActuatorState:
    """Advance the body node over dt with the heat accumulated since the last call [A]."""
    q_be = (state.t_body - params.t_env) / params.r_be
    t_body = state.t_body + (state.body_heat - q_be * dt) / params.c_b
    return state.replace(t_body=t_body, body_heat=jnp.zeros_like(state.body_heat))


def thermal_step(
    params: ActuatorParams, state: ActuatorState, power: jax.Array, dt: float
) -> ActuatorState:
    """One explicit Euler step of the whole 3-node network (HEBI.md §3) for Joule power P [A]."""
    return thermal_slow_step(params, thermal_fast_step(params, state, power, dt), dt)


def thermal_steady_state(params: ActuatorParams, power: jax.Array) -> jax.Array:
    """Steady temperatures [A, 3] (winding, housing, body) for constant power: T = T_e + P·ΣR."""
    t_b = params.t_env + power * params.r_be
    t_h = t_b + power * params.r_hb
    t_w = t_h + power * params.r_wh
    return jnp.stack([t_w, t_h, t_b], axis=-1)


class SubstepOut(typing.NamedTuple):
    """Diagnostics of one physics substep, each [A]."""

    effort: jax.Array  # mean joint torque k·(θ_g − q) + c·(ω_g − q̇) over the substep, N·m
    tau_target: jax.Array  # firmware effort target τ*, N·m
    pwm: jax.Array  # duty cycle at the end of the substep
    saturated: jax.Array  # bool: τ* at its clamp or pwm at its bound
    power: jax.Array  # mean Joule power, W


def _gear_step(params, state, tau_target, max_pwm, q, qd, h):
    """One internal semi-implicit Euler step of the gear side; returns (state, effort, pwm, P)."""
    effort = params.spring_k * (state.gear_pos - q) + params.spring_damping * (state.gear_vel - qd)
    pwm = jnp.clip(effort_loop(params, tau_target, effort), -max_pwm, max_pwm)
    tau_m, current = motor(params, pwm, state.gear_vel, state.t_winding)
    acc = (tau_m - effort - params.gear_damping * state.gear_vel) / params.rotor_inertia
    gear_vel = state.gear_vel + h * acc
    new = state.replace(gear_vel=gear_vel, gear_pos=state.gear_pos + h * gear_vel)
    power = current**2 * winding_resistance(params, state.t_winding)
    return new, effort, pwm, power


def substep(
    params: ActuatorParams,
    state: ActuatorState,
    q: jax.Array,
    qd: jax.Array,
    dt: float,
    n_internal: int = 5,
) -> tuple[ActuatorState, SubstepOut]:
    """Advance the module by one physics substep dt given joint feedback q, q̇ [A].

    Returns the new state and the mean joint torque over the substep (apply it as MuJoCo ctrl).
    Winding and housing temperatures advance here; call `thermal_slow_step` once per control step
    for the body node (see the module docstring on float32).
    """
    p_cmd = filter_output(state)
    tau_target = position_loop(params, p_cmd, q, qd)
    max_pwm = derating(params, state.t_winding)
    h = dt / n_internal
    effort_sum = jnp.zeros_like(q)
    power_sum = jnp.zeros_like(q)
    pwm = jnp.zeros_like(q)
    for i in range(n_internal):
        q_i = q + qd * (i * h)
        state, effort, pwm, power = _gear_step(params, state, tau_target, max_pwm, q_i, qd, h)
        effort_sum = effort_sum + effort
        power_sum = power_sum + power
    power = power_sum / n_internal
    state = thermal_fast_step(params, state, power, dt)
    at_clamp = jnp.abs(tau_target) >= params.pos_clamp * (1.0 - 1e-4)
    at_pwm = jnp.abs(pwm) >= max_pwm * (1.0 - 1e-4)
    out = SubstepOut(
        effort=effort_sum / n_internal,
        tau_target=tau_target,
        pwm=pwm,
        saturated=at_clamp | at_pwm,
        power=power,
    )
    return state, out


def deflection(state: ActuatorState, q: jax.Array) -> jax.Array:
    """HEBI deflection δ = q − θ_g [A], so that effort = −k·δ (HEBI.md §1.4)."""
    return q - state.gear_pos


def deflection_velocity(state: ActuatorState, qd: jax.Array) -> jax.Array:
    """dδ/dt = q̇ − ω_g [A]."""
    return qd - state.gear_vel

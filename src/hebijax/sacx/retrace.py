"""Canonical Retrace (Munos et al. 2016, arXiv 1606.02647) for ONE sequence and ONE intention.

Shape letters: L segment length (transitions). The caller vmaps over intentions K and batch B.

For a segment (s_0, a_0, ..., s_{L-1}, a_{L-1}, s_L) with target-network values
    q_t[j]   = Q'(s_j, a_j),                    j = 0..L-1
    v_tp1[j] = V'(s_{j+1}) = E_{a ~ pi'} Q'(s_{j+1}, a),  j = 0..L-1
    log_rho[j] = log pi'(a_j | s_j) - log b(a_j | s_j)
the truncated trace coefficients are c_j = lambda * min(1, exp(log_rho[j])) (computed in log space,
SACX.md section 10) and the target is

    Q_ret[t] = q_t[t] + sum_{j=t}^{L-1} (prod_{i=t}^{j-1} disc_i) (prod_{k=t+1}^{j} c_k) delta_j,
    delta_j  = r_j + discount_j * v_tp1[j] - q_t[j],

equivalently (rlax `general_off_policy_returns_from_q_and_v`) by the backward recursion
    G[L-1] = r[L-1] + discount[L-1] * v_tp1[L-1]
    G[j]   = r[j] + discount[j] * (v_tp1[j] + c[j+1] * (G[j+1] - q_t[j+1])).
The first action a_t of each target is not importance weighted (the product starts at k = t+1), so
log_rho[0] is never used. With pi' = b and lambda = 1 this is the n-step return bootstrapped with
V'(s_L); when pi' and b disagree strongly (c ~ 0) it is the one-step target r_j + gamma V'(s_{j+1}).
"""

import jax
import jax.numpy as jnp


def trace_coefficients(log_rho_t: jax.Array, lambda_: float) -> jax.Array:
    """c_t = lambda * min(1, pi/b) = lambda * exp(min(0, log_rho)): [L] -> [L]."""
    return lambda_ * jnp.exp(jnp.minimum(0.0, log_rho_t))


def _backward_step(carry, xs):
    """One step of the backward recursion; carry = (G[j+1], q[j+1], c[j+1])."""
    g_next, q_next, c_next = carry
    r, disc, v, q, c = xs
    g = r + disc * (v + c_next * (g_next - q_next))
    return (g, q, c), g


def retrace(
    q_t: jax.Array,
    v_tp1: jax.Array,
    r_t: jax.Array,
    discount_t: jax.Array,
    log_rho_t: jax.Array,
    lambda_: float = 1.0,
) -> jax.Array:
    """Retrace targets G [L] for one sequence and one intention (see module docstring).

    q_t [L], v_tp1 [L], r_t [L], discount_t [L], log_rho_t [L] -> [L]. Gradients are stopped.
    """
    length = q_t.shape[0]
    for name, x in [("v_tp1", v_tp1), ("r_t", r_t), ("discount_t", discount_t)]:
        if x.shape != (length,):
            raise ValueError(f"retrace: {name} has shape {x.shape}, need ({length},) like q_t")
    if log_rho_t.shape != (length,):
        raise ValueError(f"retrace: log_rho_t has shape {log_rho_t.shape}, need ({length},)")
    c_t = trace_coefficients(log_rho_t, lambda_)  # [L]
    # With c[L] = 0 the last step reduces to G[L-1] = r + discount * v.
    init = (jnp.zeros_like(q_t[0]), jnp.zeros_like(q_t[0]), jnp.zeros_like(q_t[0]))
    xs = (r_t, discount_t, v_tp1, q_t, c_t)
    _, g = jax.lax.scan(_backward_step, init, xs, reverse=True)
    return jax.lax.stop_gradient(g)

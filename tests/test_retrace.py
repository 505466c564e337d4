"""Retrace targets: hand numbers, a naive O(T^2) reference and the limiting cases."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hebijax.sacx.retrace import retrace, trace_coefficients


def naive_retrace(q, v, r, disc, log_rho, lam):
    """Q_ret[t] = q[t] + sum_j (prod_{i=t}^{j-1} disc_i)(prod_{k=t+1}^{j} c_k) delta_j, float64."""
    q, v, r, disc, log_rho = (np.asarray(x, np.float64) for x in (q, v, r, disc, log_rho))
    c = lam * np.exp(np.minimum(0.0, log_rho))
    delta = r + disc * v - q
    out = np.zeros_like(q)
    for t in range(len(q)):
        total, weight = q[t], 1.0
        for j in range(t, len(q)):
            if j > t:
                weight *= disc[j - 1] * c[j]
            total += weight * delta[j]
        out[t] = total
    return out


def test_trace_coefficients_hand():
    # lambda = 0.9: min(1, 2) = 1 -> 0.9; min(1, 0.25) -> 0.225; exp(0) = 1 -> 0.9
    c = trace_coefficients(jnp.log(jnp.array([2.0, 0.25, 1.0])), 0.9)
    np.testing.assert_allclose(c, [0.9, 0.225, 0.9], rtol=1e-6)


def test_hand_computed_t3():
    # gamma 0.9, c = [unused, 0.5, min(1, e^2) = 1]
    # G2 = 1 + 0.9 * 4 = 4.6
    # G1 = 1 + 0.9 * (3 + 1 * (4.6 - 3)) = 1 + 0.9 * 4.6 = 5.14
    # G0 = 1 + 0.9 * (2 + 0.5 * (5.14 - 2)) = 1 + 0.9 * 3.57 = 4.213
    q = jnp.array([1.0, 2.0, 3.0])
    v_tp1 = jnp.array([2.0, 3.0, 4.0])
    r = jnp.ones(3)
    log_rho = jnp.array([5.0, jnp.log(0.5), 2.0])  # the first entry must be ignored
    g = retrace(q, v_tp1, r, jnp.full(3, 0.9), log_rho, 1.0)
    np.testing.assert_allclose(g, [4.213, 5.14, 4.6], rtol=1e-6)


def test_first_action_not_weighted():
    args = (jnp.array([1.0, 2.0]), jnp.array([3.0, 4.0]), jnp.ones(2), jnp.full(2, 0.5))
    a = retrace(*args, jnp.array([-30.0, 0.0]))
    b = retrace(*args, jnp.array([30.0, 0.0]))
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("lam", [1.0, 0.95, 0.5])
def test_matches_naive_reference(lam):
    rng = np.random.default_rng(3)
    length = 12
    q, v, r = rng.normal(size=(3, length))
    disc = rng.uniform(0.8, 1.0, size=length)
    log_rho = rng.normal(scale=1.5, size=length)
    g = retrace(*(jnp.asarray(x, jnp.float32) for x in (q, v, r, disc, log_rho)), lam)
    np.testing.assert_allclose(g, naive_retrace(q, v, r, disc, log_rho, lam), rtol=1e-5, atol=1e-5)


def test_on_policy_lambda1_is_n_step_return():
    # pi' = b (log_rho = 0), lambda = 1, and V'(s_{j+1}) = Q'(s_{j+1}, a_{j+1}) (e.g. a
    # deterministic target policy): the corrections telescope and
    # G_t = sum_{j>=t} gamma^(j-t) r_j + gamma^(L-t) V'(s_L).
    rng = np.random.default_rng(0)
    length, gamma = 6, 0.9
    q = rng.normal(size=length)
    v_last = 2.5
    v = np.append(q[1:], v_last)
    r = rng.normal(size=length)
    g = retrace(
        *(jnp.asarray(x, jnp.float32) for x in (q, v, r)),
        jnp.full(length, gamma),
        jnp.zeros(length),
        1.0,
    )
    n_step = [
        sum(gamma ** (j - t) * r[j] for j in range(t, length)) + gamma ** (length - t) * v_last
        for t in range(length)
    ]
    np.testing.assert_allclose(g, n_step, rtol=1e-5)


def test_strong_disagreement_cuts_to_one_step():
    # c = exp(min(0, -50)) ~ 2e-22: G_j = r_j + gamma V'(s_{j+1})
    q = jnp.array([10.0, -3.0, 7.0, 1.0])
    v = jnp.array([1.0, 2.0, 3.0, 4.0])
    r = jnp.array([0.5, 0.0, 1.0, -1.0])
    g = retrace(q, v, r, jnp.full(4, 0.99), jnp.full(4, -50.0), 1.0)
    np.testing.assert_allclose(g, r + 0.99 * v, rtol=1e-6)


def test_gradient_is_stopped():
    f = lambda q: jnp.sum(retrace(q, q + 1.0, jnp.ones(3), jnp.full(3, 0.9), jnp.zeros(3), 1.0))
    np.testing.assert_array_equal(jax.grad(f)(jnp.ones(3)), jnp.zeros(3))


def test_vmaps_over_batch_and_intentions():
    rng = np.random.default_rng(1)
    q, v, r, lr = (jnp.asarray(rng.normal(size=(4, 5, 3)), jnp.float32) for _ in range(4))
    disc = jnp.full((4, 5, 3), 0.9)
    f = jax.vmap(jax.vmap(lambda *a: retrace(*a, 1.0), in_axes=1, out_axes=1))
    g = f(q, v, r, disc, lr)  # [B, L, K]
    ref = naive_retrace(q[2, :, 1], v[2, :, 1], r[2, :, 1], disc[2, :, 1], lr[2, :, 1], 1.0)
    np.testing.assert_allclose(g[2, :, 1], ref, rtol=1e-5, atol=1e-5)


def test_bad_shapes_raise():
    with pytest.raises(ValueError, match="v_tp1"):
        retrace(jnp.ones(3), jnp.ones(4), jnp.ones(3), jnp.ones(3), jnp.ones(3))
    with pytest.raises(ValueError, match="log_rho_t"):
        retrace(jnp.ones(3), jnp.ones(3), jnp.ones(3), jnp.ones(3), jnp.ones(2))

"""Terrains: the arena floor, the pedestal grid, and per-episode heights without recompilation."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from hebijax import creatures
from hebijax.creatures import terrain as tr

H_MAX = 0.04  # m (Daisy4's limit in the paper's ablation)


@pytest.fixture(scope="module")
def daisy6_pedestals():
    return creatures.load("daisy6", terrain="pedestals")


def test_arena_cannot_be_left_in_an_episode():
    # Fastest paper gait 1.45 m/s (Flori, Table 2) × 20 s = 29 m < 50 m half-size.
    assert 1.45 * 20.0 < tr.ARENA_HALF_SIZE
    m = creatures.load("daisy4").mj_model
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_size[floor][0] == tr.ARENA_HALF_SIZE


def test_pedestal_grid_and_start_pad():
    centers = np.array(tr.pedestal_centers())
    # 16×16 tiles at 0.5 m pitch: centres ±0.25, ±0.75, … ±3.75; the 4×4 within ±0.75 are removed.
    assert len(centers) == 16 * 16 - 4 * 4
    assert np.abs(centers).max() == pytest.approx(3.75)
    assert np.max(np.abs(centers), axis=1).min() == pytest.approx(1.25)


def test_pedestal_spec(daisy6_pedestals):
    s, m = daisy6_pedestals.spec, daisy6_pedestals.mj_model
    assert s.terrain == "pedestals" and len(s.pedestal_geom_ids) == 240
    ids = list(s.pedestal_geom_ids)
    assert np.all(m.geom_type[ids] == mujoco.mjtGeom.mjGEOM_BOX)
    assert np.all(m.geom_contype[ids] == tr.PEDESTAL_BITS) and np.all(m.geom_conaffinity[ids] == 0)
    # At rest (h = 0) every top is flush with the floor: z = 0 − 0.25 half-height.
    assert np.allclose(m.geom_pos[ids, 2], -tr.PEDESTAL_HALF_HEIGHT)
    # The robot is the same as on the flat floor.
    flat = creatures.load("daisy6").spec
    assert s.act_dim == flat.act_dim and s.init_qpos == flat.init_qpos


def test_sample_heights_keys():
    k1, k2 = jax.random.key(1), jax.random.key(2)
    h1 = tr.sample_pedestal_heights(k1, 240, H_MAX)
    assert h1.shape == (240,)
    assert np.all((np.asarray(h1) >= 0) & (np.asarray(h1) <= H_MAX))
    assert not np.allclose(h1, tr.sample_pedestal_heights(k2, 240, H_MAX))
    np.testing.assert_array_equal(h1, tr.sample_pedestal_heights(k1, 240, H_MAX))


def test_jitted_reset_traced_once_and_moves_only_pedestals(daisy6_pedestals):
    c = daisy6_pedestals
    ids = np.asarray(c.spec.pedestal_geom_ids)
    traces = []

    @jax.jit
    def reset(key):
        traces.append(1)
        h = tr.sample_pedestal_heights(key, ids.size, H_MAX)
        return tr.apply_pedestal_heights(c.mjx_model, c.spec, h)

    m1, m2 = reset(jax.random.key(1)), reset(jax.random.key(2))
    m1_again = reset(jax.random.key(1))
    assert len(traces) == 1
    z1, z2 = np.asarray(m1.geom_pos[:, 2]), np.asarray(m2.geom_pos[:, 2])
    assert m1.geom_pos.shape == c.mjx_model.geom_pos.shape
    assert not np.allclose(z1[ids], z2[ids])
    np.testing.assert_array_equal(z1, np.asarray(m1_again.geom_pos[:, 2]))
    others = np.setdiff1d(np.arange(c.mj_model.ngeom), ids)
    np.testing.assert_array_equal(z1[others], np.asarray(c.mjx_model.geom_pos[others, 2]))
    # Tops are at the sampled heights: z_centre = h − 0.25.
    h1 = np.asarray(tr.sample_pedestal_heights(jax.random.key(1), ids.size, H_MAX))
    np.testing.assert_allclose(z1[ids], h1 - tr.PEDESTAL_HALF_HEIGHT, atol=1e-7)


def test_raised_pedestal_supports_a_foot(daisy6_pedestals):
    """MuJoCo C on the moved geom data: a foot over a 0.1 m pedestal touches its top."""
    c = daisy6_pedestals
    m = mujoco.MjModel.from_xml_string(creatures.build_xml("daisy6", "pedestals"))
    heights = jnp.full((len(c.spec.pedestal_geom_ids),), 0.1)
    moved = tr.apply_pedestal_heights(c.mjx_model, c.spec, heights)
    m.geom_pos[:] = np.asarray(moved.geom_pos)
    d = mujoco.MjData(m)
    d.qpos[:] = c.spec.init_qpos
    d.qpos[0] = 2.0  # over the pedestal field
    d.qpos[2] += 0.099  # lifted by the pedestal height less 1 mm: feet 1 mm into the tops
    mujoco.mj_forward(m, d)
    peds = set(c.spec.pedestal_geom_ids)
    dists = [d.contact.dist[i] for i in range(d.ncon) if {*d.contact.geom[i]} & peds]
    assert len(dists) == 6 and np.allclose(dists, -0.001, atol=1e-4)


def test_wrap_pedestal_xy_hand_values():
    base = jnp.array([[-3.75, 0.25], [3.75, -3.75]])
    # robot (5, 0): tile 0 x: -3.75 + 8 round(8.75 / 8 = 1.09) = 4.25; y: round(-0.03) = 0.
    # tile 1 x: round(1.25 / 8 = 0.16) = 0 -> 3.75 (1.25 m away already).
    np.testing.assert_allclose(
        tr.wrap_pedestal_xy(base, jnp.array([5.0, 0.0])), [[4.25, 0.25], [3.75, -3.75]]
    )
    # robot (-12.3, 9): tile 0 x: round(-8.55 / 8 = -1.07) = -1 -> -11.75;
    #   y: round(8.75 / 8 = 1.09) = 1 -> 8.25
    # tile 1 x: round(-16.05 / 8 = -2.01) = -2 -> -12.25; y: round(12.75 / 8 = 1.59) = 2 -> 12.25
    np.testing.assert_allclose(
        tr.wrap_pedestal_xy(base, jnp.array([-12.3, 9.0])), [[-11.75, 8.25], [-12.25, 12.25]]
    )
    np.testing.assert_allclose(tr.wrap_pedestal_xy(base, jnp.zeros(2)), base)  # the start
    assert tr.PEDESTAL_PERIOD == 8.0


def test_bad_inputs():
    flat = creatures.load("daisy4")
    with pytest.raises(ValueError, match="not 'pedestals'"):
        tr.apply_pedestal_heights(flat.mjx_model, flat.spec, jnp.zeros(3))
    c = creatures.load("daisy6", terrain="pedestals")
    with pytest.raises(ValueError, match="expected \\(240,\\)"):
        tr.apply_pedestal_heights(c.mjx_model, c.spec, jnp.zeros(3))

"""The package imports and the simulation stack (mujoco, mjx, jax) works under jit."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

import hebijax

_PENDULUM = """
<mujoco>
  <option timestep="0.005"/>
  <worldbody>
    <body pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.02" mass="1"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_version_is_semver():
    parts = hebijax.__version__.split(".")
    assert len(parts) == 3 and all(p.isdigit() for p in parts)


def test_tiny_mjcf_steps_under_jit_and_matches_mujoco():
    model = mujoco.MjModel.from_xml_string(_PENDULUM)
    data = mujoco.MjData(model)
    data.qpos[0] = 0.3
    mx = mjx.put_model(model)
    dx = mjx.put_data(model, data)
    step = jax.jit(mjx.step)
    for _ in range(50):
        dx = step(mx, dx)
        mujoco.mj_step(model, data)
    assert jnp.all(jnp.isfinite(dx.qpos))
    # A released pendulum swings toward the bottom: |angle| shrinks from 0.3 rad.
    assert abs(float(dx.qpos[0])) < 0.3
    # float32 MJX against float64 MuJoCo over 50 contact-free steps.
    np.testing.assert_allclose(np.asarray(dx.qpos), data.qpos, atol=1e-4)

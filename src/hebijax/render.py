"""Headless still images of creatures: `python -m hebijax.render --creature NAME --out FILE.png`.

The OpenGL backend is chosen before MuJoCo is imported: `MUJOCO_GL` if set, else the first of
egl, osmesa that can make a context (probed in a subprocess); if none works the command stops
with a message naming what was tried and how to fix it.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

BACKENDS = ("egl", "osmesa")
_PROBE = "import mujoco; c = mujoco.GLContext(16, 16); c.make_current(); c.free()"


def choose_gl_backend() -> str:
    """Sets and returns MUJOCO_GL; raises RuntimeError naming the backends tried."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    if "mujoco" in sys.modules:
        raise RuntimeError(
            "mujoco was imported before MUJOCO_GL was set, so its OpenGL backend is fixed: "
            "set MUJOCO_GL=egl (or osmesa) in the environment, or import hebijax.render first"
        )
    errors = []
    for backend in BACKENDS:
        env = dict(os.environ, MUJOCO_GL=backend)
        env.pop("PYOPENGL_PLATFORM", None)
        probe = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True
        )
        if probe.returncode == 0:
            os.environ["MUJOCO_GL"] = backend
            return backend
        errors.append(f"{backend}: {probe.stderr.strip().splitlines()[-1:]}")
    raise RuntimeError(
        "no headless OpenGL backend works (tried "
        + "; ".join(errors)
        + "). Install libegl1 + libgl1-mesa-dri (EGL) or libosmesa6 (OSMesa), "
        "or set MUJOCO_GL yourself."
    )


def render_creature(
    name: str,
    terrain: str = "flat",
    width: int = 480,
    height: int = 360,
    h_max: float = 0.1,
    seed: int = 0,
):
    """RGB image [H, W, 3] uint8 of the creature in its default pose (pedestals at U(0, h_max))."""
    choose_gl_backend()
    import jax
    import mujoco
    import numpy as np

    from hebijax import creatures
    from hebijax.creatures import terrain as tr

    c = creatures.load(name, terrain)
    m = mujoco.MjModel.from_xml_string(creatures.build_xml(name, terrain))  # a private copy
    if terrain == "pedestals":
        ids = np.asarray(c.spec.pedestal_geom_ids)
        h = tr.sample_pedestal_heights(jax.random.key(seed), ids.size, h_max)
        m.geom_pos[ids, 2] = np.asarray(h) - tr.PEDESTAL_HALF_HEIGHT
    d = mujoco.MjData(m)
    d.qpos[:] = c.spec.init_qpos
    mujoco.mj_forward(m, d)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = d.subtree_com[c.spec.torso_body_id]
    extent = float(np.ptp(d.geom_xpos[m.geom_bodyid > 0], axis=0).max())
    cam.distance = 2.2 * max(extent, 0.6) + (3.0 if terrain == "pedestals" else 0.0)
    cam.azimuth, cam.elevation = 135.0, -20.0 if terrain == "flat" else -35.0
    with mujoco.Renderer(m, height=height, width=width) as renderer:
        renderer.update_scene(d, camera=cam)
        return renderer.render().copy()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hebijax.render", description=__doc__)
    parser.add_argument("--creature", required=True, help="a name from hebijax.creatures.names()")
    parser.add_argument("--out", required=True, help="output .png path")
    parser.add_argument("--terrain", default="flat", help="flat | pedestals")
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    parser.add_argument("--h-max", type=float, default=0.1, help="pedestal height bound (m)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        backend = choose_gl_backend()
    except RuntimeError as err:
        print(f"render: {err}", file=sys.stderr)
        return 2
    try:
        image = render_creature(
            args.creature, args.terrain, args.width, args.height, args.h_max, args.seed
        )
    except ValueError as err:  # unknown creature or terrain: the message lists the known ones
        print(f"render: {err}", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(args.out, image)
    print(f"wrote {args.out} ({args.width}x{args.height}, MUJOCO_GL={backend})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

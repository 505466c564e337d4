"""Probe: how high does a constant action lift each foot, and how far does the torso tilt?

The robot is reset and held at one constant action in the policy's units ([-1, 1] per joint,
mapped to [δmin, δmax] as the experiment maps them) for a few seconds. It prints each foot's
mean height over the last second (the privileged simulator measure that scores LiftFoot: the
lowest point of the foot above the lowest foot) and the largest |roll|, |pitch| in that second
(the criterion allows 0.4 rad). It asks whether a held lift is reachable within a creature's
action range at all; `--range knee=0.6` tries a what-if range (`creatures.with_action_range`).

`--search FOOT` replaces hand-picked actions by a cross-entropy search over constant actions
(`--population` candidates per round, vmapped, for `--rounds` rounds): it maximises the foot's
mean height over the last second, less 1 m per radian by which the largest |roll|, |pitch| of the
whole hold exceeds 0.4 rad (the success bound), plus half the centre of mass's signed margin
inside the support polygon of the other feet (capped at 3 cm; it rewards the weight shift that
must come before a static lift, where the height alone is flat at zero), and prints the best
action it met.

Usage:
    python benchmarks/lift_probe.py dog --action lf_hip=-1,lf_knee=1,rb_knee=1
    python benchmarks/lift_probe.py dog --range knee=0.6 --action lf_hip=-1,lf_knee=1
    python benchmarks/lift_probe.py dog --search 1 --range knee=0.3
    python benchmarks/lift_probe.py dog --search 1 --init lf_hip=-1,lf_knee=1 --std 0.3
"""

from __future__ import annotations

import argparse

import numpy as np


def parse_action(text: str, joint_names) -> np.ndarray:
    """ "lf_hip=-1,lf_knee=1" -> [A] action in [-1, 1], 0 elsewhere; ValueError names bad items."""
    a = np.zeros(len(joint_names), np.float32)
    for item in (i.strip() for i in text.split(",") if i.strip()):
        name, sep, value = item.partition("=")
        if not sep or name.strip() not in joint_names:
            raise ValueError(
                f"--action item {item!r}: expected JOINT=VALUE with JOINT one of "
                f"{list(joint_names)}"
            )
        v = float(value)
        if not -1.0 <= v <= 1.0:
            raise ValueError(f"--action item {item!r}: the value must be in [-1, 1]")
        a[list(joint_names).index(name.strip())] = v
    return a


TILT_BOUND = 0.4  # rad, the success criterion's |roll|, |pitch| bound (hebijax.tasks)


def polygon_margin(point, polygon):
    """Signed distance (m) of point [2] inside the convex polygon [P, 2] (any vertex order):
    positive inside, negative outside (the nearest edge line's distance). Traceable."""
    import jax.numpy as jnp

    rel = polygon - polygon.mean(axis=0)
    ccw = polygon[jnp.argsort(jnp.arctan2(rel[:, 1], rel[:, 0]))]  # [P, 2] counter-clockwise
    edge = jnp.roll(ccw, -1, axis=0) - ccw  # [P, 2]
    to_point = point - ccw  # [P, 2]
    cross = edge[:, 0] * to_point[:, 1] - edge[:, 1] * to_point[:, 0]
    return jnp.min(cross / jnp.linalg.norm(edge, axis=1))


def make_holder(name: str, seconds: float, ranges: dict):
    """(joint names, steps per second, jitted fn: actions [P, A] in [-1, 1] -> heights [P, T, n]
    m, tilt [P, T] rad, margins [P, T, n] m: the COM's margin inside the other feet's polygon)."""
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv
    from hebijax.experiment import action_to_offset

    c = creatures.with_action_range(creatures.load(name), ranges)
    s, cfg = c.spec, henv.EnvConfig()
    low, high = jnp.asarray(s.action_low), jnp.asarray(s.action_high)
    keys = [f"foot_height_{i + 1}" for i in range(s.n_feet)]
    state0 = jax.jit(lambda k: henv.reset(c, cfg, k)[0])(jax.random.key(0))  # one program
    steps = round(seconds / cfg.control_dt)
    mass = c.mjx_model.body_mass / jnp.sum(c.mjx_model.body_mass)  # [nbody]
    sites = jnp.asarray(s.foot_site_ids)  # [n, P]
    others = [[j for j in range(s.n_feet) if j != i] for i in range(s.n_feet)]

    def margins(data):  # -> [n] m
        com = jnp.sum(mass[:, None] * data.xipos, axis=0)[:2]
        points = data.site_xpos[sites]  # [n, P, 3]
        lowest = jnp.take_along_axis(points, points[..., 2:].argmin(axis=1)[:, None], axis=1)
        feet = lowest[:, 0, :2]  # [n, 2]
        return jnp.stack([polygon_margin(com, feet[jnp.asarray(o)]) for o in others])

    def one(action):  # [A] -> [T, n], [T]
        d = action_to_offset(action, low, high)

        def body(state, _):
            state = henv.step(c, cfg, state, d)[0]
            p = henv.privileged(c, state.data)
            tilt = jnp.maximum(jnp.abs(p["roll"]), jnp.abs(p["pitch"]))
            return state, (jnp.stack([p[k] for k in keys]), tilt, margins(state.data))

        return jax.lax.scan(body, state0, None, length=steps)[1]  # [T, n], [T], [T, n]

    return s.joint_names, round(1.0 / cfg.control_dt), jax.jit(jax.vmap(one))


def summarise_hold(heights: np.ndarray, tilt: np.ndarray, margins: np.ndarray, last: int) -> dict:
    """heights [T, n], tilt [T], margins [T, n] -> means over the last `last` steps, tilts."""
    return {
        "foot_heights": heights[-last:].mean(axis=0),  # [n] m
        "margins": margins[-last:].mean(axis=0),  # [n] m
        "max_tilt": float(tilt[-last:].max()),  # the last second
        "max_tilt_all": float(tilt.max()),  # the whole hold
    }


def hold(name: str, action: np.ndarray, seconds: float, ranges: dict) -> dict:
    _, last, run = make_holder(name, seconds, ranges)
    heights, tilt, margins = (np.asarray(x)[0] for x in run(action[None]))
    return summarise_hold(heights, tilt, margins, last)


MARGIN_WEIGHT, MARGIN_CAP = 0.5, 0.03  # search shaping: 0.5 x the COM margin, capped at 3 cm


def lift_score(heights, tilt, margins, foot: int, last: int) -> np.ndarray:
    """[P, T, n], [P, T], [P, T, n] -> [P]: foot's mean height in the last steps (m), plus
    MARGIN_WEIGHT x its mean COM margin there (capped at MARGIN_CAP), less 1 m per rad by which
    the whole hold's largest tilt exceeds TILT_BOUND."""
    lifted = heights[:, -last:, foot - 1].mean(axis=1)
    margin = np.minimum(margins[:, -last:, foot - 1].mean(axis=1), MARGIN_CAP)
    return lifted + MARGIN_WEIGHT * margin - np.maximum(0.0, tilt.max(axis=1) - TILT_BOUND)


def cem_update(samples: np.ndarray, scores: np.ndarray, n_elite: int, min_std: float = 0.05):
    """samples [P, A], scores [P] -> (mean [A], std [A]) of the n_elite best, std >= min_std."""
    elite = samples[np.argsort(scores)[::-1][:n_elite]]
    return elite.mean(axis=0), np.maximum(elite.std(axis=0), min_std)


def search(
    name, foot, seconds, ranges, population=64, rounds=8, n_elite=8, seed=0, init=None, std0=0.6
) -> dict:
    """Cross-entropy search over constant actions for the highest held lift of `foot`, from
    the mean `init` ([A], zeros if None) and std `std0`."""
    names, last, run = make_holder(name, seconds, ranges)
    rng = np.random.default_rng(seed)
    mean = np.zeros(len(names)) if init is None else np.asarray(init, np.float64)
    std = np.full(len(names), std0)
    best = {"score": -np.inf}
    for r in range(rounds):
        samples = np.clip(mean + std * rng.standard_normal((population, len(names))), -1, 1)
        if r:
            samples[0] = mean  # the current mean is re-evaluated each round
        heights, tilt, margins = (np.asarray(x) for x in run(samples.astype(np.float32)))
        scores = lift_score(heights, tilt, margins, foot, last)
        i = int(np.argmax(scores))
        if scores[i] > best["score"]:
            best = {"score": float(scores[i]), "action": samples[i]}
            best.update(summarise_hold(heights[i], tilt[i], margins[i], last))
        mean, std = cem_update(samples, scores, n_elite)
        h, m = 100 * best["foot_heights"][foot - 1], 100 * best["margins"][foot - 1]
        t = best["max_tilt_all"]
        print(
            f"round {r + 1}/{rounds}: best: foot {foot} {h:.1f} cm up, COM margin {m:.1f} cm, "
            f"tilt {t:.2f} rad",
            flush=True,
        )
    pairs = zip(names, best["action"], strict=True)
    best["text"] = ",".join(f"{n}={v:.2f}" for n, v in pairs if abs(v) >= 0.01)
    return best


def main(argv=None) -> None:
    # pose_probe is a sibling script (benchmarks/ is on the path)
    from pose_probe import add_range_argument, parse_ranges, range_label

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creature")
    p.add_argument("--action", action="append", default=[], help="JOINT=V,...; repeatable")
    add_range_argument(p)
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--search", type=int, default=0, metavar="FOOT", help="search a lift of FOOT")
    p.add_argument("--population", type=int, default=64)
    p.add_argument("--rounds", type=int, default=8)
    p.add_argument("--init", default="", help="JOINT=V,...: the search's initial mean")
    p.add_argument("--std", type=float, default=0.6, help="the search's initial std")
    args = p.parse_args(argv)
    from hebijax import creatures

    names = creatures.load(args.creature).spec.joint_names
    ranges = parse_ranges(args.range, "--range")
    label = range_label(ranges)
    results = []
    if args.search:
        init = parse_action(args.init, names)
        best = search(
            args.creature,
            args.search,
            args.seconds,
            ranges,
            args.population,
            args.rounds,
            init=init,
            std0=args.std,
        )
        results.append((f"best of search {args.search}: {best['text']}", best))
    for text in args.action or ([] if args.search else [""]):
        results.append(
            (text or "zero", hold(args.creature, parse_action(text, names), args.seconds, ranges))
        )
    print(
        "| creature | action | foot heights (cm) | COM margins (cm) "
        "| max abs roll, pitch: last s, whole hold (rad) |"
    )
    print("|---|---|---|---|---|")
    for text, r in results:
        heights = ", ".join(f"{100 * h:.1f}" for h in r["foot_heights"])
        margins = ", ".join(f"{100 * m:.1f}" for m in r["margins"])
        tilts = f"{r['max_tilt']:.2f}, {r['max_tilt_all']:.2f}"
        print(f"| {args.creature}{label} | {text} | {heights} | {margins} | {tilts} |")


if __name__ == "__main__":
    main()

"""Finding 12's evidence: trust-region spikes and the policy freezes after them, per run.

Reads a run's per-chunk learner diagnostics (its workdir, or its metrics.jsonl or .jsonl.gz:
chunk means over the chunk's updates) and lists every spike, a chunk whose mean policy gradient
norm passes --spike (default 1e3; normal chunks sit at 0.2-5) after one below it, with the
adapted KL weight, the chunks until the mean KL to the target policy is back above --frozen-kl
(default 0.1; the shipped epsilon is 1 nat), and each lane's episode returns over the 5 chunks
before and after. The summary gives the share of lane-chunks (from chunk 6 on) with the KL below
--frozen-kl: chunks in which the policy barely moved from its last target copy.

With --by-arm (a program of config.arms arms, read from the run's config.json) it also scores
each arm against the first one by Finding 12's rule (session 41): an arm passes if at least 2/3
of its lanes have no spike after chunk 10, or its frozen share is below the first arm's, and its
mean first-sequence return over episodes --window (default 61-100) is at least 0.9x the first
arm's.

Usage:
    python benchmarks/kl_spikes.py docs/results/d4_walk_480/metrics.jsonl.gz [more runs ...]
"""

from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

from hebijax import report


def run_dir(path: str) -> pathlib.Path:
    """A run's workdir from itself or from the path of its metrics.jsonl(.gz)."""
    p = pathlib.Path(path)
    return p if p.is_dir() else p.parent


def read_rows(path: str) -> list[dict]:
    """A run's metrics rows (`hebijax.report.load_metrics`) from its workdir or from the path
    of its metrics.jsonl(.gz)."""
    return report.load_metrics(run_dir(path))


def episodes(rows: list[dict]) -> list[int]:
    """Each chunk's cumulative episode count per lane (its list position + 1 if not logged)."""
    return [r.get("episodes", i + 1) for i, r in enumerate(rows)]


def lane_series(rows: list[dict], lane: str) -> dict[str, np.ndarray]:
    get = lambda key: np.asarray([r[f"{lane}/learner/{key}"] for r in rows], float)
    returns = [sum(v for k, v in r.items() if k.startswith(f"{lane}/return_seq")) for r in rows]
    return {
        "grad": get("policy_grad_norm"),
        "kl": get("kl_mean_to_target"),
        "weight": get("kl_mean_weight"),
        "ret": np.asarray(returns, float),
    }


def spikes(s: dict[str, np.ndarray], spike: float, frozen_kl: float) -> list[dict]:
    out = []
    for c in np.flatnonzero(s["grad"] > spike):
        if c > 0 and s["grad"][c - 1] > spike:
            continue  # the same event
        later = np.flatnonzero((np.arange(len(s["kl"])) > c) & (s["kl"] >= frozen_kl))
        out.append({
            "chunk": int(c) + 1,
            "grad": s["grad"][c],
            "weight": s["weight"][c],
            "frozen_chunks": int(later[0] - c - 1) if later.size else None,
            "before": s["ret"][max(0, c - 5) : c].mean() if c else float("nan"),
            "after": s["ret"][c + 1 : c + 6].mean() if c + 1 < len(s["ret"]) else float("nan"),
        })  # fmt: skip
    return out


def lane_names(rows: list[dict]) -> list[str]:
    """The run's lanes, "lane0", "lane1", ... in lane order."""
    return sorted(
        {k.split("/")[0] for k in rows[0] if k.startswith("lane")}, key=lambda n: int(n[4:])
    )


def frozen_count(s: dict[str, np.ndarray], frozen_kl: float) -> tuple[int, int]:
    """(chunks from chunk 6 on with the KL to target below frozen_kl, chunks from chunk 6 on)."""
    return int(np.sum(s["kl"][5:] < frozen_kl)), max(0, len(s["kl"]) - 5)


def first_sequence_mean(rows: list[dict], lane: str, window: tuple[int, int]) -> float:
    """Mean first-sequence return (summed over tasks) of `lane` over the chunks whose
    cumulative episode count lies in window (inclusive); a chunk is one episode per lane."""
    lo, hi = window
    vals = [
        sum(v for k, v in r.items() if k.startswith(f"{lane}/return_seq0/"))
        for r, e in zip(rows, episodes(rows), strict=True)
        if lo <= e <= hi
    ]
    return float(np.mean(vals)) if vals else float("nan")


def arm_summary(
    rows: list[dict], arms: list[str], spike: float, frozen_kl: float,
    window: tuple[int, int] = (61, 100), after_chunk: int = 10,
) -> list[dict]:  # fmt: skip
    """Per arm (lanes laid out arm-major, as experiment.lane_layout does): lanes with no spike
    after `after_chunk`, frozen lane-chunks, the window's mean first-sequence return, and
    Finding 12's verdict against arms[0]."""
    lanes = lane_names(rows)
    if len(lanes) % len(arms):
        raise ValueError(f"{len(lanes)} lanes do not split into the {len(arms)} arms {arms}")
    per = len(lanes) // len(arms)
    out = []
    for a, name in enumerate(arms):
        arm_lanes = lanes[a * per : (a + 1) * per]
        series = [lane_series(rows, lane) for lane in arm_lanes]
        counts = [frozen_count(s, frozen_kl) for s in series]
        returns = [first_sequence_mean(rows, lane, window) for lane in arm_lanes]
        out.append({
            "arm": name,
            "lanes": per,
            "spike_free": sum(not np.any(s["grad"][after_chunk:] > spike) for s in series),
            "frozen": sum(c for c, _ in counts),
            "chunks": sum(t for _, t in counts),
            "return": float(np.mean(returns)),
        })  # fmt: skip
    base = out[0]
    for arm in out:
        share = arm["frozen"] / max(arm["chunks"], 1)
        fewer_spikes = 3 * arm["spike_free"] >= 2 * arm["lanes"]
        fewer_frozen = share < base["frozen"] / max(base["chunks"], 1)
        arm["passes"] = (
            None
            if arm is base
            else bool((fewer_spikes or fewer_frozen) and arm["return"] >= 0.9 * base["return"])
        )
    return out


def _print_arms(rows: list[dict], run_dir: pathlib.Path, args) -> None:
    from hebijax.experiment import arm_names

    arms = arm_names(json.loads((run_dir / "config.json").read_text()).get("arms", ""))
    lo, hi = args.window
    have = [e for e in episodes(rows) if lo <= e <= hi]
    span = f"{have[0]}-{have[-1]}" if have else "none"
    print(f"\nby arm (against {arms[0] or 'the only arm'!r}; returns over episodes {lo}-{hi}, "
          f"of which the run has {span}):")  # fmt: skip
    print("| arm | lanes without a spike after chunk 10 | frozen lane-chunks | first-sequence "
          "return | passes Finding 12's rule |")  # fmt: skip
    print("|---|---|---|---|---|")
    for a in arm_summary(rows, arms, args.spike, args.frozen_kl, (lo, hi)):
        verdict = "(base)" if a["passes"] is None else ("yes" if a["passes"] else "no")
        share = a["frozen"] / max(a["chunks"], 1)
        print(f"| {a['arm']} | {a['spike_free']} of {a['lanes']} | {a['frozen']} of "
              f"{a['chunks']} ({share:.1%}) | {a['return']:.1f} | {verdict} |")  # fmt: skip


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("metrics", nargs="+", help="metrics.jsonl(.gz) of runs")
    p.add_argument("--spike", type=float, default=1e3, help="chunk-mean policy grad norm")
    p.add_argument("--frozen-kl", type=float, default=0.1, help="chunk-mean KL to the target")
    p.add_argument("--by-arm", action="store_true", help="score config.arms' arms (Finding 12)")
    p.add_argument("--window", type=int, nargs=2, default=(61, 100), metavar=("LO", "HI"),
                   help="episodes of the first-sequence return (inclusive)")  # fmt: skip
    args = p.parse_args(argv)
    for path in args.metrics:
        rows = read_rows(path)
        lanes = lane_names(rows)
        print(f"\n{path}: {len(lanes)} lanes, {len(rows)} chunks")
        head = ["lane", "chunk", "grad norm", "KL weight", "chunks frozen after"]
        print("| " + " | ".join(head + ["return 5 before", "5 after"]) + " |")
        print("|---|---|---|---|---|---|---|")
        frozen = total = 0
        for lane in lanes:
            s = lane_series(rows, lane)
            f, t = frozen_count(s, args.frozen_kl)
            frozen, total = frozen + f, total + t
            for e in spikes(s, args.spike, args.frozen_kl):
                print(f"| {lane} | {e['chunk']} | {e['grad']:.3g} | {e['weight']:.3g} | "
                      f"{e['frozen_chunks']} | {e['before']:.1f} | {e['after']:.1f} |")  # fmt: skip
        print(f"lane-chunks with KL to target < {args.frozen_kl} (from chunk 6): {frozen} of "
              f"{total} ({frozen / max(total, 1):.1%})")  # fmt: skip
        if args.by_arm:
            _print_arms(rows, run_dir(path), args)


if __name__ == "__main__":
    main()

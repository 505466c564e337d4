"""Finding 12's evidence: trust-region spikes and the policy freezes after them, per run.

Reads a run's per-chunk learner diagnostics (its workdir, or its metrics.jsonl or .jsonl.gz:
chunk means over the chunk's updates) and lists every spike, a chunk whose mean policy gradient
norm passes --spike (default 1e3; normal chunks sit at 0.2-5) after one below it, with the
adapted KL weight, the chunks until the mean KL to the target policy is back above --frozen-kl
(default 0.1; the shipped epsilon is 1 nat), and each lane's episode returns over the 5 chunks
before and after. The summary gives the share of lane-chunks (from chunk 6 on) with the KL below
--frozen-kl: chunks in which the policy barely moved from its last target copy.

Usage:
    python benchmarks/kl_spikes.py docs/results/d4_walk_480/metrics.jsonl.gz [more runs ...]
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from hebijax import report


def read_rows(path: str) -> list[dict]:
    """A run's metrics rows (`hebijax.report.load_metrics`) from its workdir or from the path
    of its metrics.jsonl(.gz)."""
    p = pathlib.Path(path)
    return report.load_metrics(p if p.is_dir() else p.parent)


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


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("metrics", nargs="+", help="metrics.jsonl(.gz) of runs")
    p.add_argument("--spike", type=float, default=1e3, help="chunk-mean policy grad norm")
    p.add_argument("--frozen-kl", type=float, default=0.1, help="chunk-mean KL to the target")
    args = p.parse_args(argv)
    for path in args.metrics:
        rows = read_rows(path)
        lanes = sorted({k.split("/")[0] for k in rows[0] if k.startswith("lane")})
        print(f"\n{path}: {len(lanes)} lanes, {len(rows)} chunks")
        head = ["lane", "chunk", "grad norm", "KL weight", "chunks frozen after"]
        print("| " + " | ".join(head + ["return 5 before", "5 after"]) + " |")
        print("|---|---|---|---|---|---|---|")
        frozen = total = 0
        for lane in lanes:
            s = lane_series(rows, lane)
            frozen += int(np.sum(s["kl"][5:] < args.frozen_kl))
            total += max(0, len(rows) - 5)
            for e in spikes(s, args.spike, args.frozen_kl):
                print(f"| {lane} | {e['chunk']} | {e['grad']:.3g} | {e['weight']:.3g} | "
                      f"{e['frozen_chunks']} | {e['before']:.1f} | {e['after']:.1f} |")  # fmt: skip
        print(f"lane-chunks with KL to target < {args.frozen_kl} (from chunk 6): {frozen} of "
              f"{total} ({frozen / max(total, 1):.1%})")  # fmt: skip


if __name__ == "__main__":
    main()

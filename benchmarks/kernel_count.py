"""Count the kernels one control step launches, from the compiled program's optimized HLO.

Issue 8 asks what bounds a missed speed target. The env step's time hardly depends on the batch
(B = 1 to ~100 on an H100/H200), which points at a serial chain of small kernels. This counts
that chain: it compiles `jit(vmap(hebijax.env.step))` for B robots, reads XLA's optimized HLO
(`compiled.as_text()`), and counts the instructions that run as kernels in each computation
that is not itself a kernel body. A fusion counts once; a while loop counts its body and
condition once per trip, where XLA knows the trip count (`known_trip_count`), else
`--unknown-trips` times (MJX's constraint solver loop runs up to `opt.iterations` times); a
conditional counts its largest branch. Bookkeeping instructions (parameters, tuples, bitcasts,
...) cost nothing. With `--ms-per-step` (a measured time per control step on the same card) it
prints the time per kernel that the count implies.

What a "kernel" is depends on the backend: on a GPU each counted instruction is one launch (a
fusion, a cuBLAS call, a copy); on the CPU it is one loop nest, run without a launch. So only a
GPU count bounds the GPU's time; a CPU count is the same program's structure, for comparison.

Usage:
    python benchmarks/kernel_count.py --creature daisy4 --batch 15 --ms-per-step 13.7
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys

import common

# Instructions that launch nothing (layout, tuple plumbing, control flow counted through).
FREE = {
    "parameter",
    "constant",
    "get-tuple-element",
    "tuple",
    "bitcast",
    "after-all",
    "add-dependency",
    "opt-barrier",
    "partition-id",
    "replica-id",
    "domain",
}
_HEADER = re.compile(r"^(ENTRY\s+)?%?([\w.\-]+)\s.*\{\s*$")
_NAME = re.compile(r"^\s*(?:ROOT\s+)?%?([\w.\-]+)\s*=\s*(.*)$")
_COND = re.compile(r"condition=%?([\w.\-]+)")
_BODY = re.compile(r"body=%?([\w.\-]+)")
_TO_APPLY = re.compile(r"to_apply=%?([\w.\-]+)")
_BRANCHES = re.compile(r"branch_computations=\{([^}]*)\}")
_TRUE_FALSE = re.compile(r"(?:true|false)_computation=%?([\w.\-]+)")
_TRIP = re.compile(r'"known_trip_count"\s*:\s*\{\s*"n"\s*:\s*"(\d+)"')


@dataclasses.dataclass(frozen=True)
class Instruction:
    opcode: str
    attrs: str  # the text after the operand list: calls=, body=, backend_config=, ...
    empty: bool = False  # an array result with a zero-length dimension (no data to move)


_ARRAY_TYPE = re.compile(r"^\w+\[([\d,]*)\]")


def _zero_size(type_text: str) -> bool:
    """Whether an HLO result type is one array with a zero-length dimension ('f32[15,0]{1,0}');
    tuples and scalars are not."""
    m = _ARRAY_TYPE.match(type_text)
    return bool(m and m.group(1)) and "0" in m.group(1).split(",")


def _skip_type(text: str) -> str:
    """`text` after its leading HLO type, e.g. '(s32[], f32[4]{0}) while(...)' -> 'while(...)'."""
    if text.startswith("("):
        depth = 0
        for i, ch in enumerate(text):
            depth += ch == "("
            depth -= ch == ")"
            if depth == 0:
                return text[i + 1 :].lstrip()
    return text.split(" ", 1)[1] if " " in text else ""


def parse_instruction(line: str) -> Instruction | None:
    m = _NAME.match(line)
    if not m:
        return None
    typed = m.group(2).strip()
    rest = _skip_type(typed)
    op = re.match(r"([\w\-]+)\(", rest)
    return Instruction(op.group(1), rest[op.end() :], _zero_size(typed)) if op else None


def parse_hlo(text: str) -> tuple[dict[str, list[Instruction]], str]:
    """({computation name: its instructions}, the entry computation's name) of HLO text."""
    comps: dict[str, list[Instruction]] = {}
    entry, current = "", None
    for line in text.splitlines():
        if current is None:
            m = _HEADER.match(line)
            if m and not line.startswith(" "):
                current = m.group(2)
                comps[current] = []
                entry = current if m.group(1) else entry
            continue
        if line.startswith("}"):
            current = None
            continue
        inst = parse_instruction(line)
        if inst:
            comps[current].append(inst)
    if not entry:
        raise ValueError("no ENTRY computation in the HLO text")
    return comps, entry


@dataclasses.dataclass
class Count:
    kernels: float = 0.0  # kernels per call of the entry, loops at their trip counts
    unknown_loops: float = 0.0  # while loops executed per call whose trip count XLA does not know
    predicate_reads: float = 0.0  # condition evaluations of those loops (host reads on a GPU)
    zero_size: float = 0.0  # kernels (in `kernels`) whose result has no elements: copies of
    # MJX's empty Data fields; XLA may skip them, so they bound the count from above
    by_opcode: dict[str, float] = dataclasses.field(default_factory=dict)


def count(comps: dict[str, list[Instruction]], name: str, unknown_trips: int, out: Count, mult=1.0):
    """Add the kernels of computation `name`, run `mult` times, to `out` (recursing into loops,
    conditionals and calls; not into fusions' or reducers' bodies, which run inside a kernel)."""
    for inst in comps[name]:
        if inst.opcode in FREE:
            continue
        if inst.opcode == "while":
            trip_m = _TRIP.search(inst.attrs)
            trips = int(trip_m.group(1)) if trip_m else unknown_trips
            if not trip_m:
                out.unknown_loops += mult
                out.predicate_reads += mult * (trips + 1)
            count(comps, _BODY.search(inst.attrs).group(1), unknown_trips, out, mult * trips)
            cond = _COND.search(inst.attrs).group(1)
            count(comps, cond, unknown_trips, out, mult * (trips + 1))
        elif inst.opcode == "conditional":
            branches = _BRANCHES.search(inst.attrs)
            names = (
                [b.strip().lstrip("%") for b in branches.group(1).split(",")]
                if branches
                else _TRUE_FALSE.findall(inst.attrs)
            )
            sizes = []
            for b in names:
                sub = Count()
                count(comps, b, unknown_trips, sub)
                sizes.append(sub)
            big = max(sizes, key=lambda c: c.kernels)
            _merge(out, big, mult)
            out.kernels += mult  # the predicate's read / the branch select
            out.by_opcode["conditional"] = out.by_opcode.get("conditional", 0.0) + mult
        elif inst.opcode == "call":
            count(comps, _TO_APPLY.search(inst.attrs).group(1), unknown_trips, out, mult)
        else:
            out.kernels += mult
            out.zero_size += mult * inst.empty
            out.by_opcode[inst.opcode] = out.by_opcode.get(inst.opcode, 0.0) + mult
    return out


def _merge(out: Count, sub: Count, mult: float) -> None:
    out.kernels += mult * sub.kernels
    out.unknown_loops += mult * sub.unknown_loops
    out.predicate_reads += mult * sub.predicate_reads
    out.zero_size += mult * sub.zero_size
    for k, v in sub.by_opcode.items():
        out.by_opcode[k] = out.by_opcode.get(k, 0.0) + mult * v


def count_hlo(text: str, unknown_trips: int) -> Count:
    comps, entry = parse_hlo(text)
    return count(comps, entry, unknown_trips, Count())


def env_step_hlo(creature_name: str, batch: int, impl: str = "jax") -> tuple[str, int]:
    """(the optimized HLO of jit(vmap(env.step)) for `batch` robots on MJX implementation
    `impl`, the model's opt.iterations). Under "warp" each physics call is one custom call
    (MuJoCo Warp's kernels run inside it, uncounted); what is counted is the XLA around it."""
    import functools

    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv

    creature = creatures.with_physics_impl(creatures.load(creature_name), impl, worlds=batch)
    config = henv.EnvConfig()
    keys = jax.random.split(jax.random.key(0), batch)
    states = jax.jit(jax.vmap(lambda k: henv.reset(creature, config, k)[0]))(keys)
    action = jnp.zeros((batch, len(creature.spec.action_low)), jnp.float32)  # [B, A]
    step = jax.jit(jax.vmap(functools.partial(henv.step, creature, config)))
    compiled = step.lower(states, action).compile()
    return compiled.as_text(), int(creature.mj_model.opt.iterations)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creature", default="daisy4")
    p.add_argument("--batch", type=int, default=15, help="robots B (vmapped)")
    p.add_argument(
        "--unknown-trips",
        type=int,
        default=None,
        help="trips assumed for loops of unknown length (default: the model's opt.iterations)",
    )
    p.add_argument("--ms-per-step", type=float, default=None, help="measured ms per control step")
    p.add_argument("--impl", default="jax", choices=("jax", "warp"), help="MJX implementation")
    p.add_argument(
        "--warp-cpu",
        action="store_true",
        help="count --impl warp on Warp's CPU back end (the program's structure, not a GPU's)",
    )
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    args = p.parse_args(argv)
    import jax

    if args.impl == "warp" and jax.default_backend() != "gpu" and not args.warp_cpu:
        p.error(f"--impl warp on backend {jax.default_backend()!r}: needs a GPU, or --warp-cpu")
    text, iterations = env_step_hlo(args.creature, args.batch, args.impl)
    # fmt: off
    # the solver runs at least 1 and at most opt.iterations iterations per physics step
    trip_cases = sorted({1, iterations if args.unknown_trips is None else args.unknown_trips})
    head = ["creature", "B", "impl", "trips per unknown loop", "kernels per control step",
            "of which zero-size", "loops of unknown length", "their predicate reads",
            "kernels by opcode (top 6)"]
    rows = []
    for trips in trip_cases:
        c = count_hlo(text, trips)
        top = sorted(c.by_opcode.items(), key=lambda kv: -kv[1])[:6]
        rows.append([args.creature, args.batch, args.impl, trips, round(c.kernels),
                     round(c.zero_size), round(c.unknown_loops), round(c.predicate_reads),
                     ", ".join(f"{k} {v:.0f}" for k, v in top)])
    # fmt: on
    note = (
        "Static count from the optimized HLO of `jit(vmap(hebijax.env.step))` "
        "(`benchmarks/kernel_count.py`): a fusion counts once, a loop its body per trip "
        "(known trip counts from XLA; loops of unknown length, MJX's solver, at the trips "
        "column: at least 1, at most opt.iterations), a conditional its largest branch. On a GPU "
        "each is a launch; on the CPU a loop nest. Zero-size: results with no elements (MJX's "
        "empty Data fields), which XLA may not launch. Under impl warp each MuJoCo Warp call is "
        "one custom-call; its own kernels are not in the count."
    )
    if args.ms_per_step:
        per = [1000.0 * args.ms_per_step / row[4] for row in rows]
        note += (
            f" At the measured {args.ms_per_step} ms per control step: "
            + " to ".join(f"{x:.2f}" for x in sorted(per))
            + " µs per kernel."
        )
    table = common.markdown_table(head, rows)
    common.emit(
        "Kernels per control step (kernel_count.py)", table + "\n" + note + "\n", args.no_write
    )


if __name__ == "__main__":
    sys.exit(main())

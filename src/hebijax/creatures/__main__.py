"""`python -m hebijax.creatures [--json] [--write-xml]`: the zoo table, or regenerate xml/.

Columns: name, legs, act_dim, feet, points_per_foot, mass_kg, obs_dim. obs_dim comes from
`hebijax.env.obs_dim` (default EnvConfig) when that module is importable, else from the paper's
formula (appendix, Table 4): O = 11·A + h·(2 + 3·n·j + 3) with history h = 2.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import pathlib
import sys

REPO_ROOT = pathlib.Path(__file__).resolve().parents[3]
HISTORY = 2  # h, paper appendix


def paper_obs_dim(act_dim: int, n_feet: int, points: int, h: int = HISTORY) -> int:
    """11 per actuator (6 readings + ν = 5 filter states) + h·(roll, pitch, n·j·3 feet, gyro 3).

    E.g. Daisy6: 11·18 + 2·(2 + 6·1·3 + 3) = 198 + 46 = 244 (paper Table 4).
    """
    return 11 * act_dim + h * (2 + n_feet * points * 3 + 3)


def _obs_dim(creature) -> int:
    try:
        from hebijax import env
    except ImportError:
        env = None
    if env is not None and hasattr(env, "obs_dim") and hasattr(env, "EnvConfig"):
        return int(env.obs_dim(creature, env.EnvConfig()))
    s = creature.spec
    return paper_obs_dim(s.act_dim, s.n_feet, s.points_per_foot)


def rows() -> list[dict]:
    from hebijax import creatures

    out = []
    for name in creatures.names():
        c = creatures.load(name)
        s = c.spec
        out.append(
            {
                "name": name,
                "legs": s.n_feet,
                "act_dim": s.act_dim,
                "feet": s.n_feet,
                "points_per_foot": s.points_per_foot,
                "mass_kg": round(s.mass_kg, 3),
                "obs_dim": _obs_dim(c),
            }
        )
    return out


def write_xml(root: pathlib.Path = REPO_ROOT) -> list[pathlib.Path]:
    """Writes xml/creatures/<name>.xml and xml/parts/<part>.xml from the builder."""
    from hebijax import creatures
    from hebijax.creatures import partsxml

    written = []
    for name in creatures.names():
        path = root / "xml" / "creatures" / f"{name}.xml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(creatures.build_xml(name))
        written.append(path)
    for name, text in partsxml.all_parts_xml().items():
        path = root / "xml" / "parts" / f"{name}.xml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hebijax.creatures", description=__doc__)
    parser.add_argument("--json", action="store_true", help="print JSON rows instead of a table")
    parser.add_argument("--write-xml", action="store_true", help="regenerate xml/ from the builder")
    args = parser.parse_args(argv)
    if args.write_xml:
        for path in write_xml():
            print(path.relative_to(REPO_ROOT))
        return 0
    with contextlib.redirect_stdout(io.StringIO()):  # mujoco.mjx prints a warp notice on import
        table = rows()
    if args.json:
        print(json.dumps(table, indent=1))
        return 0
    cols = list(table[0])
    print("  ".join(f"{c:>15}" for c in cols))
    for r in table:
        print("  ".join(f"{r[c]!s:>15}" for c in cols))
    return 0


if __name__ == "__main__":
    sys.exit(main())

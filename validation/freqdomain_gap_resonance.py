"""Gap resonance of the catamaran tow (seed Fig. 10, Tab. 3): identified vs predicted modes.

Runs (or reuses, when the stored database matches the case) the BEM of the twin barges and of
the single barge of ``cases/catamaran_tow.toml``, identifies the gap modes from the peaks of
barge 1's damping, and writes beside them the seed's deep-water formula, the finite-depth
dispersion relation and Molin's (2001) 2D formulas:

    <out>/gap_resonance.md    Tab. 3 (markdown), mean errors, every peak found
    <out>/gap_resonance.png   Fig. 10: A66, B66, A22, B22 of barge 1 against d/lambda

Usage::

    python validation/freqdomain_gap_resonance.py [--case cases/catamaran_tow.toml]
        [--results results/catamaran_tow/results.h5] [--out results/catamaran_tow/gap_resonance]
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import load_case  # noqa: E402
from simcat.app.pipeline import Pipeline  # noqa: E402
from simcat.freqdomain.figures import write_gap_resonance  # noqa: E402
from simcat.freqdomain.gap import gap_geometry, gap_resonance_table, mean_abs_error  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=str(ROOT / "cases" / "catamaran_tow.toml"))
    parser.add_argument("--results", help="results file (default results/<case>/results.h5)")
    parser.add_argument("--out", help="output folder (default next to the results file)")
    parser.add_argument("--body", default="barge1")
    parser.add_argument("--modes", type=int, default=7)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("capytaine").setLevel(logging.WARNING)

    case = load_case(args.case)
    results = Path(args.results) if args.results else ROOT / "results" / case.name / "results.h5"
    out = Path(args.out) if args.out else results.parent / "gap_resonance"
    main_name = case.configurations[0].name
    pipeline = Pipeline(case, results)
    databases = {main_name: pipeline.database()}
    for c in case.configurations[1:]:
        if c.name == "single":
            databases[c.name] = pipeline.database(c.name)
    written = write_gap_resonance(case, databases, out, body=args.body, modes=args.modes)
    print((out / "gap_resonance.md").read_text())
    for term in ("yaw-yaw", "sway-sway"):
        table = gap_resonance_table(databases[main_name], gap_geometry(case), args.body, modes=args.modes,
                                    reference_term=term)
        errors = mean_abs_error(table)
        best = min((v, k) for k, v in errors.items() if v == v)
        print(f"{term}: best predictor of the sloshing modes: {best[1]} (mean |error| {100 * best[0]:.1f}%)")
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

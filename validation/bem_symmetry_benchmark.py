"""Benchmark: BEM of the twin barges with and without the planes of symmetry, in one run.

Runs the twin-barge configuration of cases/catamaran_tow.toml (its own 3 m mesh, 976 panels)
at a few frequencies, alternately with the nested xOz + yOz symmetric mesh and with the plain
mesh, several times, and prints the median wall times, their ratio and the largest relative
difference of the coefficients. Usage::

    python validation/bem_symmetry_benchmark.py [--repeats 3] [--frequencies 6]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import case_from_dict  # noqa: E402
from simcat.hydro.bem import build_bem_model, solve_case  # noqa: E402
from simcat.hydro.bodies import configuration_bodies  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--frequencies", type=int, default=6)
    args = parser.parse_args()
    path = ROOT / "cases" / "catamaran_tow.toml"
    raw = tomllib.loads(path.read_text())
    raw["hydrodynamics"] = {"omega": {"start": 0.3, "stop": 1.4, "num": args.frequencies},
                            "headings": [180.0, 135.0, 90.0], "infinite_frequency": False}
    case = case_from_dict(raw, path=path)
    model = build_bem_model(case, configuration_bodies(case, "twin"))
    times: dict[bool, list[float]] = {True: [], False: []}
    results = {}
    for _ in range(args.repeats):
        for symmetry in (True, False):
            start = time.perf_counter()
            results[symmetry] = solve_case(case, "twin", symmetry=symmetry)
            times[symmetry].append(time.perf_counter() - start)
    sym, plain = statistics.median(times[True]), statistics.median(times[False])
    diff = max(np.abs(getattr(results[True], k) - getattr(results[False], k)).max()
               / np.abs(getattr(results[False], k)).max()
               for k in ("added_mass", "radiation_damping", "excitation_force"))
    print(f"twin barges, {model.nb_faces} panels, {args.frequencies} frequencies x 3 headings, "
          f"{args.repeats} repeats")
    print(f"{'path':<28}{'median [s]':>12}{'runs [s]':>30}")
    print(f"{'symmetric (' + '+'.join(model.planes) + ')':<28}{sym:>12.2f}"
          f"{', '.join(f'{t:.2f}' for t in times[True]):>30}")
    print(f"{'plain':<28}{plain:>12.2f}{', '.join(f'{t:.2f}' for t in times[False]):>30}")
    print(f"speed-up (plain / symmetric): {plain / sym:.2f}x")
    print(f"largest relative difference of A, B, F: {diff:.1e}")


if __name__ == "__main__":
    main()

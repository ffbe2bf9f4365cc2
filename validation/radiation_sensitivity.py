"""How much the radiation fit's outcome moves when its data moves far below the BEM's accuracy.

Fits the same database several times, each with A(omega) and B(omega) multiplied by
1 + eps N(0, 1) entry by entry (seeded; run 0 unperturbed), and prints per run the states,
the worst and median per-entry error, the raw passivity margin and how far the repair moved
the fit, then the spread. Two BEM runs of one case by Capytaine differ by ~1e-6 (parallel
sums), so eps = 1e-6 is the run-to-run noise. Peak weighting (the ``[radiation]`` defaults,
or ``--accuracy``). Run from the repository root::

    /work/venv/bin/python validation/radiation_sensitivity.py --db FILE | --fixture twin
        [--eps 1e-6] [--runs 6] [--accuracy 0.02]

``--db`` takes a HydroDB file or a results file (``hydro`` group), e.g. of ``simcat run``.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import time

import numpy as np
from radiation_benchmark import load  # the benchmark's --db / --fixture reader

from simcat.radiation import RadiationSpec, fit_radiation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--db", help="HydroDB or results file")
    ap.add_argument("--group", help="group of the database in --db (e.g. configurations/single)")
    src.add_argument("--fixture", choices=("single", "twin"))
    ap.add_argument("--eps", type=float, default=1e-6, help="relative perturbation (default 1e-6)")
    ap.add_argument("--runs", type=int, default=6)
    ap.add_argument("--accuracy", type=float, default=RadiationSpec().accuracy)
    args = ap.parse_args()
    logging.basicConfig(level=logging.ERROR)
    label, db0 = load(args)
    spec = RadiationSpec(accuracy=args.accuracy)
    print(f"{label}: {db0.n_dof} DOF, {len(db0.omega)} frequencies; peak weighting, accuracy "
          f"{100 * spec.accuracy:.1f}%; A, B x (1 + {args.eps:g} N(0,1)), run 0 unperturbed")
    rows = []
    for run in range(args.runs):
        rng = np.random.default_rng(run)

        def perturb(x, _rng=rng, _run=run):
            return x if _run == 0 else x * (1 + args.eps * _rng.standard_normal(x.shape))

        db = dataclasses.replace(db0, added_mass=perturb(db0.added_mass),
                                 radiation_damping=perturb(db0.radiation_damping))
        t0 = time.perf_counter()
        r = fit_radiation(db, spec).report
        fe = r.frequency_error[r.significant]
        rows.append((r.n_states, fe.max(), np.median(fe), r.passivity_margin_raw, r.passivity_change))
        print(f"  run {run}: {r.n_states:4d} states, worst {100 * fe.max():.2f}%, median "
              f"{100 * np.median(fe):.2f}%, raw margin {r.passivity_margin_raw:.3f}, repair moved "
              f"{100 * r.passivity_change:.2f}%  ({time.perf_counter() - t0:.1f} s)", flush=True)
    a = np.array(rows)
    print(f"spread over {args.runs} runs: states {a[:, 0].min():.0f}-{a[:, 0].max():.0f}, worst "
          f"{100 * a[:, 1].min():.2f}-{100 * a[:, 1].max():.2f}%, median "
          f"{100 * a[:, 2].min():.2f}-{100 * a[:, 2].max():.2f}%, repair "
          f"{100 * a[:, 4].min():.2f}-{100 * a[:, 4].max():.2f}%")


if __name__ == "__main__":
    main()

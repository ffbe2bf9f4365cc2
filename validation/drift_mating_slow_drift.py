"""Slow drift of the moored mating stage: a 3-hour JONSWAP sea with and without drift forces.

    python validation/drift_mating_slow_drift.py [--out DIR] [--hs 1.25] [--tp 8.0] [--heading 135]

cases/float_over_mating.toml (spar hull between the twin barges, LMUs and fenders, general
path), extended in DIR/drift_mating.toml by ``[hydrodynamics] mean_drift = true`` (the BEM is
solved once with the drift operator, ~5 x a plain BEM) and two 3-hour JONSWAP simulations of
the same sea and seed, ``drift_force = "none"`` and ``"newman"``. Printed per body DOF (surge,
sway, yaw of each body): the mean, standard deviation and largest excursion of the offset in
both runs, the mean drift force, and the stored records' path. Nothing is asserted: the
numbers are for docs/drift.md.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def case_text(hs: float, tp: float, heading: float, duration: float) -> str:
    parent = ROOT / "cases" / "float_over_mating.toml"
    hydro = tomllib.loads(parent.read_text())["hydrodynamics"]
    om = hydro["omega"]
    omega = (f"{{start = {om['start']}, stop = {om['stop']}, num = {om['num']}}}"
             if isinstance(om, dict) else str(list(om)))
    sims = "".join(f"""
[[simulations]]
name = "drift_{mode}"
waves = "jonswap"
hs = {hs}
tp = {tp}
gamma = 3.3
heading = {heading}
seed = 11
allow_outside_band = true
duration = {duration}
dt = 0.025
ramp = 100.0
integrator = "general"
drift_force = "{mode}"
""" for mode in ("none", "newman"))
    return f"""extends = "{parent}"
name = "drift_mating"
description = "float_over_mating with the mean drift operator: slow drift in a 3-hour sea"

[hydrodynamics]
omega = {omega}
headings = {list(hydro['headings'])}
infinite_frequency = {str(hydro.get('infinite_frequency', False)).lower()}
mean_drift = true
{sims}"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "drift_mating"))
    ap.add_argument("--hs", type=float, default=1.25)
    ap.add_argument("--tp", type=float, default=8.0)
    ap.add_argument("--heading", type=float, default=135.0)
    ap.add_argument("--duration", type=float, default=10800.0)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    case = out / "drift_mating.toml"
    case.write_text(case_text(args.hs, args.tp, args.heading, args.duration))
    t0 = time.perf_counter()
    for only in ("drift_none", "drift_newman"):
        done = subprocess.run([sys.executable, "-m", "simcat", "--quiet", "simulate", str(case),
                               "--out", str(out), "--only", only], cwd=ROOT)
        if done.returncode != 0:
            return done.returncode
    print(f"case {case}: BEM, fit and both runs {time.perf_counter() - t0:.0f} s")
    with h5py.File(out / "results.h5", "r") as f:
        runs = {m: f[f"simulations/drift_{m}"] for m in ("none", "newman")}
        names = [n.decode() if isinstance(n, bytes) else str(n)
                 for n in runs["none"]["dof_names"][()]]
        t = runs["none"]["time"][()]
        tail = t >= 100.0
        print(f"JONSWAP Hs {args.hs} m, Tp {args.tp} s, heading {args.heading} deg, "
              f"{args.duration:.0f} s after a 100 s ramp")
        print(f"{'DOF':18s} {'mean none':>10s} {'mean newman':>12s} {'std none':>9s} "
              f"{'std newman':>10s} {'max|x| none':>11s} {'max|x| newman':>13s} {'mean F_drift':>13s}")
        mean_f = runs["newman"]["mean_drift_force"][()]
        for i, name in enumerate(names):
            if not name.endswith((".surge", ".sway", ".yaw")):
                continue
            a = runs["none"]["motion"][()][tail, i]
            b = runs["newman"]["motion"][()][tail, i]
            print(f"{name:18s} {a.mean():10.3g} {b.mean():12.3g} {a.std():9.3g} {b.std():10.3g} "
                  f"{np.abs(a).max():11.3g} {np.abs(b).max():13.3g} {mean_f[i]:13.3g}")
    print(f"records: {out / 'results.h5'} (simulations/drift_none, simulations/drift_newman)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

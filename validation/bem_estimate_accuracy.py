"""The pre-solve BEM estimate against the solve: measured/estimated time and memory.

For every shipped case and configuration it prints the estimate from the default rates (no
solve). Then, each in a fresh process (so that one solve's caches and heap do not enter the
next one's memory), it solves a few of them at fewer frequencies (the estimate is linear in the
frequencies: a reduced grid checks the same model at a fraction of the cost), with the
calibration probe of :mod:`simcat.hydro.calibration` run whatever the default estimate (the
pipeline runs it above 30 s), and some at all their frequencies as the pipeline would (the
probe only above 30 s, else the default rates); the estimate made as the pipeline makes it
(:func:`simcat.hydro.cost.with_shared`, :func:`simcat.hydro.calibration.calibrated_cost`),
the solve measured by :class:`simcat.app.guards.BEMMeter` (wall time; peak resident memory
above the start), and measured/estimated printed with the aim of a factor 1.5 (issue 31).
Figures to ``validation/out/bem_estimate_accuracy.json``. The README's main job's shared solve (twin
barges with the single barge from their matrices) is solved at all its 102 frequencies. Usage::

    python validation/bem_estimate_accuracy.py [--frequencies 6] [--only LABEL ...] [--full LABEL ...]

About 5 min on two idle cores; the machine's load is printed before and after: on a
machine whose load changes during a solve no probe promises 1.5x.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

MEASURED = {   # label (the figures' key): (case file, configuration, with the configurations of its hulls)
    "catamaran_tow_twin_with_single": ("cases/catamaran_tow.toml", "twin", True),
    "catamaran_tow_single": ("cases/catamaran_tow.toml", "single", False),
    "float_over_mating": ("cases/float_over_mating.toml", "main", False),
    "float_over_mating_moored_drift": ("cases/float_over_mating_moored.toml", "main", False),
    "newman_hinged_barges": ("cases/newman_hinged_barges.toml", "main", False),
    "newman_hinged_barge_mode": ("cases/newman_hinged_barge_mode.toml", "main", False),
}


def _reduced(case, frequencies: int):
    """The case at ``frequencies`` of its own, spread over its band (all of them for 0)."""
    omega = np.asarray(case.hydrodynamics.omega, dtype=float)
    if frequencies <= 0 or frequencies >= len(omega):
        return case
    pick = np.unique(np.linspace(0, len(omega) - 1, frequencies).round().astype(int))
    return dataclasses.replace(case, hydrodynamics=dataclasses.replace(case.hydrodynamics, omega=omega[pick]))


def solve_one(path: str, name: str, shared: bool, frequencies: int) -> dict:
    """Estimate and solve one configuration in this process (the child's part)."""
    from simcat.app.guards import BEMMeter
    from simcat.app.loader import load_case
    from simcat.hydro.bem import solve_case
    from simcat.hydro.calibration import calibrated_cost, measure_rates
    from simcat.hydro.cost import estimate_bem_cost, with_shared
    from simcat.hydro.reuse import sub_configurations
    from simcat.hydro.shared import solve_shared

    case = _reduced(load_case(ROOT / path), frequencies)
    subs = list(sub_configurations(case, name)) if shared else []
    cost = with_shared(case, estimate_bem_cost(case, name), subs)
    default = cost.seconds
    if frequencies > 0:   # a reduced grid: the probe whatever the default estimate
        cost = calibrated_cost(case, name, cost, rates=measure_rates(case, name, cost.planes))
    else:                 # the whole case: as the pipeline does (the probe above 30 s)
        cost = calibrated_cost(case, name, cost)
    meter = BEMMeter()
    if subs:
        solve_shared(case, [name, *subs])
    else:
        solve_case(case, name)
    seconds, memory = meter.seconds(), meter.peak_added()
    return {"panels": cost.panels, "frequencies": cost.frequencies, "problems": cost.problems,
            "drift_points": cost.drift_points, "seconds": seconds, "estimated_seconds": cost.seconds,
            "default_seconds": default, "time_ratio": seconds / cost.seconds, "calibrated": bool(cost.calibration),
            "memory_MB": (memory or float("nan")) / 1e6, "estimated_memory_MB": cost.memory / 1e6,
            "memory_ratio": (memory or float("nan")) / cost.memory}


def _estimates() -> dict:
    from simcat.app.loader import load_case
    from simcat.hydro.cost import estimate_bem_cost

    out: dict = {}
    print("default estimates of the shipped cases (no solve):")
    for path in sorted((ROOT / "cases").glob("*.toml")):
        case = load_case(path)
        for config in case.configurations:
            cost = estimate_bem_cost(case, config.name)
            out.setdefault(path.stem, {})[config.name] = {"seconds": cost.seconds, "memory_MB": cost.memory / 1e6,
                                                          "panels": cost.panels}
            print(f"  {path.name} {config.name}: {cost.panels} panels, {cost.frequencies} frequencies, "
                  f"{cost.problems} problems" + (f", drift at {cost.drift_points} points" if cost.drift_points else "")
                  + f": ~{cost.seconds:.0f} s, {cost.memory / 1e6:.0f} MB")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frequencies", type=int, default=6)
    parser.add_argument("--only", nargs="*", default=None, help="labels of MEASURED to run")
    parser.add_argument("--full", nargs="*", default=["catamaran_tow_twin_with_single", "newman_hinged_barges",
                                                       "newman_hinged_barge_mode"],
                        help="labels solved at all their frequencies (default: the README's main job's shared "
                             "solve, about 1 min on two idle cores, and Newman's barges, seconds)")
    parser.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        path, name, shared, nf = args.child
        print(json.dumps(solve_one(path, name, shared == "1", int(nf))))
        return
    from validation.figures_out import write_figures

    figures: dict = {"estimates": _estimates(), "measured": {}}
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"load before: {load}; OMP_NUM_THREADS {os.environ.get('OMP_NUM_THREADS', 'unset')}")
    for label, (path, name, shared) in MEASURED.items():
        if args.only is not None and label not in args.only:
            continue
        proc = subprocess.run([sys.executable, __file__, "--child", path, name, "1" if shared else "0",
                               str(0 if label in args.full else args.frequencies)],
                              capture_output=True, text=True, cwd=ROOT)
        if proc.returncode != 0:
            raise SystemExit(f"{label} failed:\n{proc.stderr[-3000:]}")
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        figures["measured"][label] = r
        within = ["within" if 1 / 1.5 <= r[k] <= 1.5 else "OUTSIDE" for k in ("time_ratio", "memory_ratio")]
        print(f"  {label}: {r['panels']} panels, {r['frequencies']} frequencies, {r['problems']} problems"
              + (f", drift at {r['drift_points']} points" if r["drift_points"] else "")
              + f": time {r['seconds']:.1f} s against {r['estimated_seconds']:.1f} s (default rates "
              f"{r['default_seconds']:.1f} s): measured/estimated {r['time_ratio']:.2f} ({within[0]} 1.5x); memory "
              f"+{r['memory_MB']:.1f} MB against {r['estimated_memory_MB']:.1f} MB: {r['memory_ratio']:.2f} "
              f"({within[1]} 1.5x)")
    print(f"load after: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    figures["frequencies"] = args.frequencies
    write_figures(__file__, figures)


if __name__ == "__main__":
    main()

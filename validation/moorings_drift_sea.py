"""The moored mating stage in its 3-hour sea with Newman's slow drift: offsets and line tensions.

Runs ``jonswap_drift_3h`` of cases/float_over_mating_moored.toml (quartering JONSWAP, Hs 1.25 m,
Tp 8 s, general path: MoorDyn's chains and hawsers, the LMUs and fenders, Newman's drift) through
the pipeline (BEM, fit, the moorings' statics, the run from the equilibrium under the sea's mean
drift), then prints from the results file:

- the mean drift force on each body, the static equilibrium under it (simcat's statics) and the
  record's mean offset after the ramp beside it;
- each body's horizontal offset (mean, std, largest) and each line's fairlead tension (at the
  start, the equilibrium under the mean drift; mean, std, largest, and the largest over it);

and draws ``<out>/moorings_drift_sea.png`` (the barges' and the spar's surge and sway, the
chains' and the hawsers' tensions against time).

Usage (from the repository root)::

    python validation/moorings_drift_sea.py [--duration S] [--out DIR]

``--duration`` shortens the run (default: the case's 10 800 s); the ramp stays 100 s.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
import tomllib
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import case_from_dict  # noqa: E402
from simcat.app.moorings import mooring_statics  # noqa: E402
from simcat.app.pipeline import Pipeline  # noqa: E402
from simcat.case import with_overrides  # noqa: E402
from simcat.timedomain.mooring_system import build_systems, static_equilibrium  # noqa: E402

CASE = ROOT / "cases" / "float_over_mating_moored.toml"
RUN = "jonswap_drift_3h"


def load(path: Path, duration: float | None):
    raw = tomllib.loads(path.read_text())
    i = [s["name"] for s in raw["simulations"]].index(RUN)
    if duration is not None:
        raw = with_overrides(raw, {f"simulations[{i}].duration": float(duration)})
    raw["simulations"] = [raw["simulations"][i]]
    return case_from_dict(raw, path=path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=str(CASE))
    parser.add_argument("--duration", type=float, help="run length [s] (default: the case's)")
    parser.add_argument("--out", default=str(ROOT / "results" / "moorings_drift_sea"))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    case = load(Path(args.case), args.duration)
    results = out / "results.h5"
    p = Pipeline(case, results)
    t0 = time.perf_counter()
    system = p.system()
    statics = mooring_statics(p)
    prep = time.perf_counter() - t0
    t0 = time.perf_counter()
    p.simulate(only=RUN)
    wall = time.perf_counter() - t0
    with h5py.File(results, "r") as f:
        g = f["simulations"][RUN]
        t = g["time"][:]
        motion = g["motion"][:]
        mean_drift = g["mean_drift_force"][:]
        force = g["element_force"][:]
        enames = [n.decode() if isinstance(n, bytes) else str(n) for n in g["element_names"][:]]
        ramp = float(g.attrs["ramp"])
    dofs = tuple(system.dof_names)
    env = case.environment
    systems = build_systems(case.stages.moorings, system.db, water_depth=env.water_depth,
                            rho=env.rho, g=env.g)
    x_drift, _ = static_equilibrium(systems, system.model.stiffness, mean_drift)
    x_calm = statics[0]
    keep = t >= ramp
    print(f"case {Path(args.case).name}, run {RUN}: {t[-1]:.0f} s at dt = {t[1] - t[0]:g} s "
          f"(ramp {ramp:g} s); BEM/fit/statics {prep:.0f} s, the run {wall:.0f} s "
          f"({wall / t[-1]:.3f} s per simulated s)")
    print("\nDOF            mean drift [kN, kN m]  calm offset  equilibrium under the drift  "
          "record mean  record std  largest |X - calm|")
    for i, d in enumerate(dofs):
        if d.split(".")[1] not in ("surge", "sway", "yaw"):
            continue
        x = motion[keep, i]
        print(f"{d:14s} {mean_drift[i] / 1e3:12.1f}        {x_calm[i]:+10.4f}   {x_drift[i]:+14.4f}"
              f"               {x.mean():+10.4f}  {x.std():9.4f}  {np.abs(x - x_calm[i]).max():10.4f}")
    lines = [s.name for s in case.stages.moorings]
    print("\nline                  at the start [kN]  mean [kN]  std [kN]  largest [kN]  largest / start")
    cols = [enames.index(n) for n in lines]
    for n, j in zip(lines, cols, strict=True):
        ten = force[keep, j]
        pre = force[0, j]            # at the equilibrium under the mean drift
        print(f"{n:20s} {pre / 1e3:16.1f}  {ten.mean() / 1e3:9.1f}  {ten.std() / 1e3:8.1f}  "
              f"{ten.max() / 1e3:11.1f}  {ten.max() / max(pre, 1.0):10.2f}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    for b in ("barge1", "barge2", "spar"):
        for dof, ls in (("surge", "-"), ("sway", "--")):
            i = dofs.index(f"{b}.{dof}")
            axes[0].plot(t, motion[:, i], ls, lw=0.6, label=f"{b}.{dof}")
    axes[0].set_ylabel("offset [m]")
    axes[0].set_title(f"{RUN}: quartering JONSWAP Hs 1.25 m, Tp 8 s, Newman's drift "
                      f"({t[-1]:.0f} s)", fontsize=9)
    for ax, sel, what in ((axes[1], [n for n in lines if not n.startswith("hawser")], "chains"),
                          (axes[2], [n for n in lines if n.startswith("hawser")], "hawsers")):
        for n in sel:
            ax.plot(t, force[:, enames.index(n)] / 1e3, lw=0.5, label=n)
        ax.set_ylabel(f"{what}: fairlead tension [kN]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(fontsize=6, ncol=4, loc="upper right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "moorings_drift_sea.png", dpi=110)
    print(f"\nfigure: {out / 'moorings_drift_sea.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

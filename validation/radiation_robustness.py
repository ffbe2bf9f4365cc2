"""The fit and the FD/TD check on copies of a stored database perturbed at the BEM's last digits.

    python validation/radiation_robustness.py [CASE] --results FILE [--copies 5] [--eps 1e-5]

Each copy multiplies the main configuration's A(omega), B(omega) (and A_inf) entry by entry by
1 + eps N(0, 1) (seeds 1, 2, ...; symmetric perturbations, so reciprocity is kept as the BEM
had it), is stored under the case's own BEM key in a results file of its own (so the
pipeline takes it as the case's database), and then runs what ``simcat check CASE`` runs: the
radiation fit with the case's ``[radiation]`` table and the check of its ``[check]`` table.
Printed per copy: fit time, states, the worst significant entry's frequency error, the motion
error against its target, the passivity margin, the check's lines beyond tolerance and its
closest line; then the spread of the states (the issue's target: within 10 %).
"""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import load_case  # noqa: E402
from simcat.app.pipeline import Pipeline  # noqa: E402


def perturb_copy(source: Path, target: Path, group: str, eps: float, seed: int) -> None:
    """Copy ``source`` to ``target`` with the database of ``group`` perturbed (in place, the
    stored key kept) and every derived artefact removed."""
    shutil.copy(source, target)
    rng = np.random.default_rng(seed)
    with h5py.File(target, "r+") as f:
        for name in ("radiation", "system", "connectors", "simulations", "check", "variants"):
            if name in f:
                del f[name]
        h = f[group.rstrip("/") + "/hydro" if group != "/" else "hydro"]
        for name in ("added_mass", "radiation_damping", "added_mass_inf"):
            if name not in h:
                continue
            x = h[name][()]
            noise = rng.normal(size=x.shape)
            noise = 0.5 * (noise + np.swapaxes(noise, -1, -2))
            h[name][...] = x * (1.0 + eps * noise)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", nargs="?", default=str(ROOT / "cases" / "catamaran_tow_timedomain.toml"))
    ap.add_argument("--results", required=True, help="results file holding the case's BEM database")
    ap.add_argument("--copies", type=int, default=5)
    ap.add_argument("--eps", type=float, default=1e-5)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    case = load_case(args.case)
    states = []
    print(f"case {case.name}, {args.copies} copies at relative noise {args.eps:g}")
    print(f"{'copy':>4s} {'fit s':>6s} {'states':>6s} {'worst entry %':>13s} {'motion %':>8s} "
          f"{'target %':>8s} {'margin':>9s} {'check':>12s}  closest line")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, args.copies + 1):
            path = Path(tmp) / f"copy{seed}" / "results.h5"
            path.parent.mkdir()
            perturb_copy(Path(args.results), path, "/", args.eps, seed)
            p = Pipeline(case, path)
            t0 = time.perf_counter()
            p.radiation()
            fit_time = time.perf_counter() - t0
            r = p.fresh_fits[p.main].report
            passed, table = p.check()
            lines = [ln for ln in table.splitlines() if ln.rstrip().endswith(("yes", "NO"))]
            bad = sum(ln.rstrip().endswith("NO") for ln in lines)
            closest = max(lines, key=_share_of_tolerance, default="")
            states.append(r.n_states)
            print(f"{seed:4d} {fit_time:6.1f} {r.n_states:6d} {100 * r.worst_entry[1]:13.2f} "
                  f"{100 * r.motion_error:8.3f} {100 * r.motion_accuracy:8.2f} "
                  f"{r.passivity_margin:9.2g} {len(lines) - bad:5d}/{len(lines):<4d}  "
                  f"{' '.join(closest.split()[:6])} ({100 * _share_of_tolerance(closest):.0f} % of tol.)")
    s = np.array(states)
    print(f"states {s.min()}-{s.max()}: spread {100 * (s.max() - s.min()) / s.min():.1f} % of the fewest")
    return 0


def _share_of_tolerance(line: str) -> float:
    """|error| / tolerance of a check line (0 where the line has no tolerance)."""
    parts = line.split()
    try:
        error, tol = float(parts[-3]), float(parts[-2])
    except (IndexError, ValueError):
        return 0.0
    return abs(error) / tol if tol > 0 else 0.0


if __name__ == "__main__":
    sys.exit(main())

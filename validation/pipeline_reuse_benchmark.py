"""Wall time of the commands a user repeats, with and without the stored artefacts, in one run.

    python validation/pipeline_reuse_benchmark.py [--case CASE] [--only NAME] [--out DIR]

Each command runs as a user runs it (``python -m simcat ...``, a fresh process), on one
results folder:

1. ``simcat bem CASE`` (preparation: the BEM database of every configuration, reused if stored);
2. cold: the stored fit, system matrices, connectors and simulations removed, then
   ``simcat simulate CASE --only NAME`` (fits the radiation, then simulates);
3. warm: ``simcat simulate CASE --only NAME --force`` (the stored fit read back, the simulation
   run again);
4. unchanged: ``simcat simulate CASE --only NAME`` (everything stored: nothing computed);
5. ``simcat run CASE`` twice: the first computes what is missing (RAOs, figures, the other
   simulations), the second is an unchanged run.

It prints each wall time and the ratio cold / warm; the log lines of each command that say
"reused" or "fitted" are counted, so the table shows what was computed.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parents[1]


def _simcat(*args: str) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "simcat", "--quiet", *args], cwd=ROOT,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        sys.exit(f"simcat {' '.join(args)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return wall, done.stderr + done.stdout


def _counts(log: str) -> str:
    fitted = log.count("radiation fitted")
    reused = log.count("stored radiation fit reused")
    ran = log.count(" simulated in ")
    kept = log.count("stored run reused")
    return f"fits {fitted}, fit reused {reused}, simulations run {ran}, reused {kept}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "catamaran_tow_timedomain.toml"))
    ap.add_argument("--only", default="regular_beam_10s", help="the simulation to time")
    ap.add_argument("--out", default=None, help="results folder (default results/<case>_reuse)")
    args = ap.parse_args(argv)
    case = Path(args.case)
    out = Path(args.out) if args.out else ROOT / "results" / f"{case.stem}_reuse"
    results = out / "results.h5"
    print(f"case {case.name}, simulation {args.only}, results {results}")

    wall, _ = _simcat("bem", str(case), "--out", str(out))
    print(f"{'preparation: simcat bem (BEM stored or solved)':58s} {wall:9.1f} s")
    with h5py.File(results, "r+") as f:                 # what the cold run must compute
        for name in ("radiation", "system", "connectors", "simulations", "variants"):
            if name in f:
                del f[name]
        for g in f.get("configurations", {}).values():
            for name in ("radiation", "system"):
                if name in g:
                    del g[name]

    rows = []
    for label, extra in (("cold: simulate --only (no stored fit)", ()),
                         ("warm: simulate --only --force (stored fit)", ("--force",)),
                         ("unchanged: simulate --only (all stored)", ())):
        wall, log = _simcat("simulate", str(case), "--out", str(out), "--only", args.only, *extra)
        rows.append((label, wall, _counts(log)))
    wall, log = _simcat("run", str(case), "--out", str(out))
    rows.append(("simcat run, first (RAOs, figures, other runs)", wall, _counts(log)))
    wall, log = _simcat("run", str(case), "--out", str(out))
    rows.append(("simcat run, unchanged", wall, _counts(log)))
    for label, wall, counts in rows:
        print(f"{label:58s} {wall:9.1f} s   {counts}")
    print(f"cold / warm simulate: {rows[0][1] / rows[1][1]:.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

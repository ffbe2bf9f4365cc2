"""The radiation fit of a case, the fast path beside the former method, in one run.

    python validation/radiation_fit_speed.py [CASE] --results FILE [--methods fast,unfactored,former]

CASE (default cases/catamaran_tow_timedomain.toml) is fitted on the database of its main
configuration stored in FILE (a results file, e.g. from ``simcat bem CASE``), with the case's
``[radiation]`` table and its connectors and extra damping (as ``simcat fit`` does). Each method
runs in a fresh process (``simcat.radiation.fit.METHOD``: ``fast``, the default;
``unfactored``, the same without the blocked triangular factor of the least-squares rows and the
repair's factor reuse and contracted cut rows, and with the full order fitted before the
bisection below it (the fast path of 2026-12-18 morning); ``former``,
``FORMER_METHOD``: every idle cut of the passivity repair kept, the response metric's rows
uncompressed, the per-entry refit before each response refit), so that its peak memory is its
own. Printed per method: wall time, CPU time, peak resident memory, states, the worst
significant entry's frequency error, the motion error, the passivity margin; and the largest
difference between the two fits (DOF-scaled).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, resource, shutil, sys, time
import numpy as np
import simcat.radiation.fit as fit_module
from simcat.app.loader import load_case
from simcat.app.pipeline import Pipeline
from simcat.radiation.inert import fit_radiation_model
case_path, results, method, out = sys.argv[1:5]
if method == "former":
    fit_module.METHOD = fit_module.FORMER_METHOD
elif method == "unfactored":
    import dataclasses
    fit_module.METHOD = dataclasses.replace(fit_module.METHOD, factored_rows=False,
                                            bisect_before_top=False)
work = out + ".h5"
shutil.copy(results, work)
p = Pipeline(load_case(case_path), work)
db, system = p.database(), p.system_matrices()
t0, c0 = time.perf_counter(), time.process_time()
fit = fit_radiation_model(db, spec=p.radiation_spec(), system=system)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
r = fit.report
np.save(out + ".npy", fit.kernel.frequency_response(1j * fit.omega))
json.dump({"wall": wall, "cpu": cpu, "states": r.n_states, "worst": r.worst_entry,
           "motion": r.motion_error, "margin": r.passivity_margin,
           "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}, open(out + ".json", "w"))
"""


def run(case: str, results: str, method: str, tmp: Path) -> dict:
    out = str(tmp / method)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", CHILD, case, results, method, out], cwd=ROOT,
                          capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{method} fit failed:\n{done.stderr[-3000:]}")
    info = json.loads(Path(out + ".json").read_text())
    info["process"] = time.perf_counter() - t0
    info["k"] = np.load(out + ".npy")
    return info


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", nargs="?", default=str(ROOT / "cases" / "catamaran_tow_timedomain.toml"))
    ap.add_argument("--results", required=True, help="results file holding the case's BEM database")
    ap.add_argument("--methods", default="fast,former",
                    help="comma-separated, from fast, unfactored, former (former takes ~13 min)")
    ap.add_argument("--fast-only", action="store_true", help="as --methods fast")
    args = ap.parse_args(argv)
    print(f"case {args.case}, database {args.results}; load average {os.getloadavg()[0]:.2f} "
          "(2 cores: above ~0.5 another process shares them and the times grow)")
    methods = ["fast"] if args.fast_only else args.methods.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        infos = {m: run(args.case, args.results, m, Path(tmp)) for m in methods}
    print(f"{'method':8s} {'wall s':>8s} {'cpu s':>8s} {'peak MB':>8s} {'states':>6s} "
          f"{'motion %':>8s} {'margin':>9s}  worst entry")
    for m, i in infos.items():
        name, err = i["worst"]
        print(f"{m:8s} {i['wall']:8.1f} {i['cpu']:8.1f} {i['rss_mb']:8.0f} {i['states']:6d} "
              f"{100 * i['motion']:8.3f} {i['margin']:9.2g}  {name} {100 * err:.2f} %")
    first = methods[0]
    for other in methods[1:]:
        a, b = infos[first]["k"], infos[other]["k"]
        d = np.sqrt(np.diagonal(np.abs(b).max(axis=0)))
        print(f"largest |K_{first} - K_{other}| / sqrt(peak_ii peak_jj): "
              f"{(np.abs(a - b).max(axis=0) / np.outer(d, d)).max():.2e}; {other} / {first}: "
              f"wall {infos[other]['wall'] / infos[first]['wall']:.2f}x, cpu "
              f"{infos[other]['cpu'] / infos[first]['cpu']:.2f}x, peak memory "
              f"{infos[other]['rss_mb'] / infos[first]['rss_mb']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

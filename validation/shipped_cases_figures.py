"""The figures docs/ quote from the shipped cases' results files: fits, Tab. 3 and the FD/TD check.

Runs (or reuses, when the stored results match the case) the stages of three shipped cases
and prints what docs/radiation.md, docs/freqdomain.md and docs/timedomain.md quote of them:

1. ``cases/catamaran_tow.toml``: the BEM's damping asymmetry, Tab. 3 (the gap modes read
   from barge 1's B66 and B22 beside the seed's Eq. 20, the finite-depth relation and Molin's
   2D formulas, with the errors against each), the default (peak-weighted) radiation fit
   (states, worst / median significant frequency error) and the plain measure of its stored
   realisation (validation/radiation_plain_measure.py: the raw data's asymmetry floor, the
   worst entry against the symmetrised and the raw BEM);
2. ``cases/catamaran_tow_timedomain.toml``: its response-weighted fit (states, motion error,
   fit time) and ``simcat check`` (lines passed (``rows``: all, ``lines``: those with a
   tolerance), the closest line to its tolerance, the
   "BEM reciprocity" lines' range, wall time);
3. ``cases/float_over_mating.toml``: its fit, accepted below target (states, worst entry).

The beams' time-domain case (``cases/twin_barges_beams_timedomain.toml``: fit and check) only
with ``--beams``: its fit is being redone (docs/timedomain.md), and docs/ quote none of its
figures from here until it is.

Writes validation/out/shipped_cases_figures.json (validation/figures_out.py): errors as
fractions, frequencies in rad/s, times in s; ``tab3.<term>.mode<n>.<formula>.{omega, error}``
(term ``B66`` or ``B22``, formula ``eq20``, ``finite_depth``, ``molin``; error relative to
the identified mode). Results go to results/<case>/results.h5 (git-ignored; an unchanged
input is reused); the time-domain case starts from a copy of catamaran_tow's file, whose BEM
it shares.

Run: ``OMP_NUM_THREADS=1 PYTHONPATH=. python validation/shipped_cases_figures.py [--beams]`` (fresh:
the two BEM runs of catamaran_tow and float_over_mating, two fits and the check; about 15
minutes on two shared cores).
"""

from __future__ import annotations

import logging
import shutil
import sys
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import write_figures  # noqa: E402
from radiation_plain_measure import plain_errors  # noqa: E402

from simcat.app.loader import load_case  # noqa: E402
from simcat.app.pipeline import Pipeline, configuration_group  # noqa: E402
from simcat.app.results.radiation import read_radiation  # noqa: E402
from simcat.freqdomain.gap import gap_geometry, gap_resonance_table, mean_abs_error  # noqa: E402

FORMULAS = {"deep water (seed Eq. 20)": "eq20", "finite depth, k_n = n pi/d": "finite_depth",
            "Molin (2001), 2D": "molin"}


def pipeline_of(name: str, start_from: str | None = None) -> Pipeline:
    """The pipeline of ``cases/<name>.toml`` on results/<name>/results.h5 (a copy of
    ``start_from``'s file when it has none yet)."""
    case = load_case(ROOT / "cases" / f"{name}.toml")
    path = ROOT / "results" / case.name / "results.h5"
    if start_from is not None and not path.exists():
        source = ROOT / "results" / start_from / "results.h5"
        if source.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, path)
    return Pipeline(case, path)


def fit_figures(pipeline: Pipeline) -> dict:
    """The main configuration's fit as stored: states, errors, fit time (fits when not stored)."""
    pipeline.radiation()
    with h5py.File(pipeline.path, "r") as f:
        stored = read_radiation(f[configuration_group(pipeline.case, pipeline.main)])
    sig = stored["significant"]
    err = np.asarray(stored["frequency_error"])[sig]
    out = {"states": int(stored["n_states"]), "worst_error": float(err.max()),
           "median_error": float(np.median(err)), "fit_time": float(stored["fit_time"]),
           "damping_asymmetry": float(stored["damping_asymmetry"])}
    for key in ("motion_error", "motion_accuracy"):
        value = stored.get(key)
        if value is not None and np.isfinite(value):
            out[key] = float(value)
    worst = [n for n, s in zip(stored["entry_names"], sig, strict=True) if s]
    out_text = worst[int(np.argmax(err))]
    print(f"   fit: {out['states']} states, worst significant entry {100 * out['worst_error']:.2f} % "
          f"({out_text}), median {100 * out['median_error']:.2f} %, "
          + (f"motion error {100 * out['motion_error']:.2f} % (target {100 * out['motion_accuracy']:.2f} %), "
             if "motion_error" in out and "motion_accuracy" in out else "")
          + f"fit {out['fit_time']:.1f} s; BEM damping asymmetry {100 * out['damping_asymmetry']:.2f} %")
    return out


def plain_measure(pipeline: Pipeline) -> dict:
    """The stored realisation against the raw and the symmetrised BEM (the plain measure)."""
    db = pipeline.database()
    model = pipeline.radiation()
    w = db.omega
    a_inf = db.added_mass_inf if db.added_mass_inf is not None else model.added_mass_inf
    k_raw = db.radiation_damping + 1j * w[:, None, None] * (db.added_mass - a_inf[None])
    keep = [db.dof_names.index(n) for n in model.dof_names]
    k_raw = k_raw[:, keep][:, :, keep]
    k_sym = 0.5 * (k_raw + np.swapaxes(k_raw, 1, 2))
    eye = np.eye(model.A.shape[0])
    k_fit = np.array([model.C @ np.linalg.solve(1j * wk * eye - model.A, model.B) for wk in w]) + model.D[None]
    floor, sig_floor = plain_errors(k_sym, k_raw)
    out = {"floor": float(floor[sig_floor].max())}
    for label, ref in (("symmetrised", k_sym), ("raw", k_raw)):
        err, sig = plain_errors(k_fit, ref)
        out[label] = float(err[sig].max())
    print(f"   plain measure: raw asymmetry floor {100 * out['floor']:.2f} %, worst entry against the "
          f"symmetrised BEM {100 * out['symmetrised']:.2f} %, against the raw BEM {100 * out['raw']:.2f} %")
    return out


def tab3(pipeline: Pipeline) -> dict:
    """Tab. 3 from barge 1's B66 and B22: each mode identified and predicted, with the errors."""
    db = pipeline.database()
    out: dict = {}
    for term, label in (("yaw-yaw", "B66"), ("sway-sway", "B22")):
        table = gap_resonance_table(db, gap_geometry(pipeline.case), "barge1", modes=7, reference_term=term)
        rows: dict = {"mean_error": {FORMULAS[k]: v for k, v in mean_abs_error(table).items()}}
        for i, n in enumerate(table.mode):
            ident = float(table.identified[i])
            row: dict = {"identified": ident}
            for name, key in FORMULAS.items():
                value = float(table.predicted[name][i])
                if np.isfinite(value):
                    row[key] = {"omega": value}
                    if np.isfinite(ident):
                        row[key]["error"] = (value - ident) / ident
            rows[f"mode{n}"] = row
            cells = " ".join(f"{k} {v['omega']:.3f}" + (f" ({100 * v['error']:+.1f}%)" if "error" in v else "")
                             for k, v in row.items() if isinstance(v, dict))
            print(f"   {label} mode {n}: identified {ident:.3f} rad/s; {cells}")
        print(f"   {label} mean |error| over the sloshing modes: "
              + ", ".join(f"{k} {100 * v:.1f}%" for k, v in rows["mean_error"].items()))
        out[label] = rows
    return out


def check_figures(pipeline: Pipeline) -> dict:
    """``simcat check``: lines passed, the closest line to its tolerance, the reciprocity lines."""
    t0 = time.perf_counter()
    passed, _ = pipeline.check()
    seconds = time.perf_counter() - t0
    with h5py.File(pipeline.path, "r") as f:
        g = f["check"]
        tests = [s.decode() if isinstance(s, bytes) else str(s) for s in g["test"][()]]
        quantities = [s.decode() if isinstance(s, bytes) else str(s) for s in g["quantity"][()]]
        error, tolerance, ok = g["error"][()], g["tolerance"][()], g["passed"][()].astype(bool)
    judged = np.isfinite(tolerance)
    ratio = np.where(judged, np.abs(error) / np.where(judged, tolerance, 1.0), -1.0)
    k = int(np.argmax(ratio))
    reciprocity = np.array([e for t, e in zip(tests, error, strict=True) if t.endswith("BEM reciprocity")])
    out = {"passed": bool(passed), "rows": len(tests), "rows_passed": int(ok.sum()),
           "lines": int(judged.sum()), "lines_passed": int((ok & judged).sum()),
           "closest": {"error": float(error[k]), "tolerance": float(tolerance[k])},
           "reciprocity": {"min": float(reciprocity.min()), "max": float(reciprocity.max())},
           "seconds": seconds}
    print(f"   check: {out['rows_passed']} of {out['rows']} lines pass ({out['lines_passed']} of the {out['lines']} "
          f"with a tolerance); closest {tests[k]} {quantities[k]} "
          f"{error[k]:.4g} of {tolerance[k]:.4g}; BEM reciprocity {100 * reciprocity.min():.1f}-"
          f"{100 * reciprocity.max():.1f} %; {seconds:.0f} s with the fit")
    return out


def main() -> int:
    beams = sys.argv[1:] == ["--beams"]
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    figures: dict = {}
    print("1. cases/catamaran_tow.toml")
    tow = pipeline_of("catamaran_tow")
    figures["catamaran_tow"] = {"tab3": tab3(tow), "fit": fit_figures(tow), "plain": plain_measure(tow)}
    print("2. cases/catamaran_tow_timedomain.toml")
    td = pipeline_of("catamaran_tow_timedomain", start_from="catamaran_tow")
    t0 = time.perf_counter()
    fit = fit_figures(td)
    fit["wall"] = time.perf_counter() - t0
    figures["catamaran_tow_timedomain"] = {"fit": fit, "check": check_figures(td)}
    print("3. cases/float_over_mating.toml")
    figures["float_over_mating"] = {"fit": fit_figures(pipeline_of("float_over_mating"))}
    if beams:
        print("4. cases/twin_barges_beams_timedomain.toml")
        td = pipeline_of("twin_barges_beams_timedomain")
        figures["twin_barges_beams_timedomain"] = {"fit": fit_figures(td), "check": check_figures(td)}
    print(f"wrote {write_figures(__file__, figures)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

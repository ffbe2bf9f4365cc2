"""The heading step across which linear interpolation of the excitation can be trusted.

Solves the single barge of ``cases/catamaran_tow.toml`` (91.44 x 27.43 x 4 m, its 3 m mesh, at
y = -34.2 m) at headings every 15 deg from 0 to 180 deg, then interpolates the excitation at
the held-out headings from every 30, 45, 60 and 90 deg (``interpolate_transfer``, the
default ``"dephased"`` method, on the BEM's own frequencies) and prints, for each step and
frequency, the largest error per DOF relative to the DOF's largest excitation over the
headings at that frequency. ``HEADING_STEP_LIMIT`` (simcat/waves/headings.py) and
docs/checks.md quote these figures; they also go to validation/out/heading_interpolation.json
(validation/figures_out.py). Run from the repository root (~20 s)::

    .venv/bin/python validation/heading_interpolation.py [--out validation/out/heading_interpolation.txt]
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from figures_out import write_figures  # noqa: E402

from simcat.app.loader import case_from_dict, load_case  # noqa: E402
from simcat.case import with_overrides  # noqa: E402
from simcat.conventions import wavenumber  # noqa: E402
from simcat.hydro.bem import solve_case  # noqa: E402
from simcat.waves import transfer  # noqa: E402
from simcat.waves.headings import interpolate_heading  # noqa: E402
from simcat.waves.transfer import interpolate_transfer  # noqa: E402

# the steps above HEADING_STEP_LIMIT (60, 90 deg) are what this script measures: let the
# interpolation take them here (the library refuses them)
transfer.interpolate_heading = functools.partial(interpolate_heading, max_step=np.pi)  # type: ignore[assignment]

ROOT = Path(__file__).resolve().parents[1]
STEPS = (30, 45, 60, 90)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="also write the table to this file")
    args = ap.parse_args()
    path = ROOT / "cases" / "catamaran_tow.toml"
    base = load_case(path)
    headings = [float(h) for h in np.arange(0.0, 180.1, 15.0)]
    case = case_from_dict(with_overrides(base.raw, {
        "hydrodynamics.omega": {"start": 0.2, "stop": 1.5, "num": 27}, "hydrodynamics.refine": [],
        "hydrodynamics.headings": headings, "hydrodynamics.infinite_frequency": False}), path=path)
    t0 = time.perf_counter()
    db = solve_case(case, "single")
    lines = [f"single barge, {len(db.omega)} frequencies {db.omega[0]:.2f}-{db.omega[-1]:.2f} rad/s, "
             f"headings every 15 deg (BEM {time.perf_counter() - t0:.0f} s)",
             "error of the interpolated excitation at the held-out headings / the DOF's largest "
             "|F| over the headings at that frequency [%], DOFs " + ", ".join(db.dof_names)]
    deg = np.rad2deg(db.heading)
    exc = db.excitation_force
    pts = np.array([b.reference_point[:2] for b in db.bodies for _ in range(6)])
    peak = np.abs(exc).max(axis=0)                                   # (nw, n)
    half_length = 0.5 * base.raw["bodies"][0]["hull"]["length"]
    kl = wavenumber(db.omega, db.water_depth, db.g) * half_length
    figures: dict = {}
    for step in STEPS:
        grid = np.isclose(np.mod(deg, step), 0.0) | np.isclose(np.mod(deg, step), step)
        got = interpolate_transfer(db.omega, db.heading[grid], exc[grid], db.omega,
                                   db.heading[~grid], points=pts, water_depth=db.water_depth,
                                   g=db.g)
        err = (np.abs(got - exc[~grid]) / np.where(peak > 0, peak, 1.0)).max(axis=0)   # (nw, n)
        lines.append(f"step {step} deg")
        row = figures[f"step{step}"] = {"surge": {}}
        for i in range(0, len(db.omega), 3):
            lines.append(f"  omega {db.omega[i]:.2f} rad/s  k L/2 {kl[i]:5.2f}  "
                         + " ".join(f"{100 * e:6.1f}" for e in err[i]))
            row["surge"][f"w{db.omega[i]:.2f}".replace(".", "_")] = {"error": float(err[i, 0]),
                                                                     "percent": 100 * float(err[i, 0])}
        long_waves = kl <= 1.2
        # each also in percent: the docs quote them as lists "4.2 / 7.5 / 17.8 / 31.9 %"
        row["long_waves"] = {key: {"error": value, "percent": 100 * value} for key, value in (
            ("surge_to_pitch", float(err[long_waves][:, [0, 1, 3, 4]].max())),
            ("yaw", float(err[long_waves][:, 5].max())),
            ("chord", float(1 - np.cos(np.deg2rad(step / 2)))))}
        lines.append(f"  k L/2 <= 1.2: surge-pitch (not heave) {100 * err[long_waves][:, [0, 1, 3, 4]].max():.1f} %, "
                     f"yaw {100 * err[long_waves][:, 5].max():.1f} %; chord of a cosine "
                     f"1 - cos(step/2) = {100 * (1 - np.cos(np.deg2rad(step / 2))):.1f} %")
    text = "\n".join(lines)
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()

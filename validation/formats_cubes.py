"""Spread of the two-cube coefficients between WAMIT, Nemoh, Capytaine and AQWA.

Reads ../shared/data/wecsim_cubes with simcat's readers, brings AQWA into the WAMIT frame
(turned by 90 deg, reference points at z = -2.5 m, rho 1025 -> 1000), and writes
``validation/out/formats_cubes.csv`` (max |X - X_WAMIT| / peak |X_WAMIT| per diagonal coefficient,
omega in 0.1..1.8 rad/s), ``formats_cubes.png`` and ``formats_cubes.json`` (per code and coefficient
the spread per DOF and its smallest and largest; ``nemoh_capytaine``: the range over both codes, also in percent;
validation/figures_out.py). Skips cleanly where the data are absent.

Run: ``python validation/formats_cubes.py``
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CANDIDATES = [ROOT.parent / "shared" / "data" / "wecsim_cubes",
              ROOT.parents[1] / "shared" / "data" / "wecsim_cubes"]
OUT = ROOT / "validation" / "out"
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def main() -> int:
    path = next((p for p in CANDIDATES if p.is_dir()), None)
    if path is None:
        print(f"skipped: reference data not found at {CANDIDATES[0]}")
        return 0
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "validation"))
    from figures_out import write_figures

    from simcat.io.common import change_reference_points, rotate_frame
    from simcat.io.formats import read_imported

    logging.basicConfig(level=logging.WARNING)
    w = read_imported(path / "wamit" / "cubes.1", rho=1000.0).db
    dbs = {"nemoh": read_imported(path / "nemoh").db,
           "capytaine": read_imported(path / "capytaine" / "cubes_hydrodynamics.nc").db}
    a = read_imported(path / "aqwa" / "cubes.AH1").db
    a = change_reference_points(rotate_frame(a, np.pi / 2), np.array([[0, 0, -2.5], [100, 0, -2.5]]))
    dbs["aqwa"] = a.replace(added_mass=a.added_mass * 1000 / 1025,
                            radiation_damping=a.radiation_damping * 1000 / 1025)
    OUT.mkdir(parents=True, exist_ok=True)
    rows = ["code,coefficient," + ",".join(f"{b}.{d}" for b in w.body_names for d in DOFS)]
    table = {}
    for code, db in dbs.items():
        m = (db.omega > 0.1) & (db.omega < 1.8)
        for key in ("added_mass", "radiation_damping"):
            ref = getattr(w, key)
            spread = []
            for i in range(w.n_dof):
                r = np.interp(db.omega[m], w.omega, ref[:, i, i])
                spread.append(np.abs(getattr(db, key)[m, i, i] - r).max() / np.abs(ref[:, i, i]).max())
            table[(code, key)] = np.array(spread)
            rows.append(f"{code},{key}," + ",".join(f"{s:.4f}" for s in spread))
    (OUT / "formats_cubes.csv").write_text("\n".join(rows) + "\n")
    print("\n".join(rows))
    names = [f"{b}_{d}" for b in w.body_names for d in DOFS]
    figures: dict = {code: {key: {"min": float(table[(code, key)].min()), "max": float(table[(code, key)].max()),
                                  **dict(zip(names, map(float, table[(code, key)]), strict=True))}
                            for key in ("added_mass", "radiation_damping")} for code in dbs}
    both = {}
    for key in ("added_mass", "radiation_damping"):
        low = min(figures[c][key]["min"] for c in ("nemoh", "capytaine"))
        high = max(figures[c][key]["max"] for c in ("nemoh", "capytaine"))
        # the docs quote the range "0.06-2.4%": its lower end in percent too
        both[key] = {"min": low, "max": high, "min_percent": 100 * low, "max_percent": 100 * high}
    figures["nemoh_capytaine"] = both
    print(f"wrote {write_figures(__file__, figures)}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = np.arange(w.n_dof)
    for ax, key in zip(axes, ("added_mass", "radiation_damping"), strict=True):
        for k, code in enumerate(dbs):
            ax.bar(x + (k - 1) * 0.27, 100 * table[(code, key)], width=0.27, label=code)
        ax.set_xticks(x, [f"{b[0]}.{d}" for b in w.body_names for d in DOFS], rotation=70)
        ax.set_yscale("log")
        ax.set_title(f"{key}: max |X - X_WAMIT| / peak, 0.1-1.8 rad/s")
        ax.set_ylabel("% of WAMIT's peak")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(OUT / "formats_cubes.png", dpi=120)
    print(f"wrote {OUT / 'formats_cubes.csv'} and {OUT / 'formats_cubes.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""How far the top of the catamaran_tow band is from the barge's first irregular frequency.

Solves the single barge of ``cases/catamaran_tow.toml`` (its 3 m mesh) at a few frequencies,
with and without the irregular-frequency lid (``[mesh] lid``), and prints the ratio lid / no
lid of the diagonal added mass and damping. The interior Dirichlet problem of a box L x B x T
has its first eigenfrequency at omega^2 = g k coth(k T), k = pi sqrt(1/L^2 + 1/B^2) (printed);
near it the BEM without a lid is contaminated, and the lid removes that. Run from the
repository root (~1 min)::

    /work/venv/bin/python validation/bem_lid_band_top.py [--omega 0.3 0.6 ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from simcat.app.loader import case_from_dict, load_case
from simcat.case import with_overrides
from simcat.hydro.bem import solve_case

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omega", type=float, nargs="+", default=[0.3, 0.6, 0.9, 1.1, 1.3, 1.4, 1.5])
    args = ap.parse_args()
    path = ROOT / "cases" / "catamaran_tow.toml"
    base = load_case(path)
    hull = base.raw["bodies"][0]["hull"]
    g = base.raw.get("environment", {}).get("g", 9.81)
    k = np.pi * np.hypot(1 / hull["length"], 1 / hull["beam"])
    w_irr = np.sqrt(g * k / np.tanh(k * hull["draft"]))
    print(f"box {hull['length']} x {hull['beam']} x {hull['draft']} m: first irregular frequency "
          f"(interior mode (1, 1)) {w_irr:.3f} rad/s")
    dbs = {}
    for lid in (False, True):
        case = case_from_dict(with_overrides(base.raw, {
            "mesh.lid": lid, "hydrodynamics.omega": list(args.omega),
            "hydrodynamics.refine": [], "hydrodynamics.headings": [90.0],
            "hydrodynamics.infinite_frequency": True}), path=path)
        t0 = time.perf_counter()
        dbs[lid] = solve_case(case, "single")
        print(f"lid {lid}: BEM {time.perf_counter() - t0:.0f} s")
    a, b = dbs[True], dbs[False]
    print("omega [rad/s]        " + " ".join(f"{w:7.3f}" for w in a.omega) + "    inf")
    for i, name in enumerate(a.dof_names):
        if name.endswith(("sway", "roll", "yaw")):
            continue    # beam-sea heading only matters for excitation; these match the others
        ra = a.added_mass[:, i, i] / b.added_mass[:, i, i]
        rb = a.radiation_damping[:, i, i] / b.radiation_damping[:, i, i]
        rinf = a.added_mass_inf[i, i] / b.added_mass_inf[i, i]
        print(f"{name:<14} A lid/no " + " ".join(f"{v:7.4f}" for v in ra) + f" {rinf:7.4f}")
        print(f"{name:<14} B lid/no " + " ".join(f"{v:7.4f}" for v in rb))


if __name__ == "__main__":
    main()

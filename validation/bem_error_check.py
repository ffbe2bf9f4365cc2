"""The BEM error estimate of ``[mesh] error_estimate`` against the true error.

1. Floating hemisphere R = 5 m (meshes of 7x28, 10x40 and 14x57 panels, polar x azimuth: panel
   size ratio ~sqrt(2) each): the observed order of surge A11, B11 and heave A33, B33 from the
   three meshes, and the estimate of the 10x40 mesh's error (from 10x40 and 14x57) against the
   true error, the difference from Hulme's (1982) surge table (A11, B11 at five K).
2. Newman's barge with its hinge mode (cases/newman_hinged_barge_mode.toml) on panel sizes
   3, 2.12 and 1.5 m (refined twice by sqrt(2)), 13 frequencies: the stored error (3 x the
   Richardson estimate, the effective ratios from the panel counts) of the first mesh from the
   first two meshes against the "true" error Q(h) - Q(0), Q(0) extrapolated from the two finer
   meshes (order 1), for each significant diagonal entry of A, B and each excitation entry.

Prints the coverage (share of the frequencies x entries where |true| <= |estimate|) and the
observed orders, and writes them to validation/out/bem_error_check.json (validation/figures_out.py).
Run: ``python validation/bem_error_check.py`` (40 s on 2 busy cores).
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import write_figures  # noqa: E402

from simcat.app.bem_error import SAFETY_FACTOR, effective_ratio, observed_order, refined_case, richardson_error  # noqa: E402
from simcat.app.loader import load_case  # noqa: E402
from simcat.app.validate import closed_forms as cf  # noqa: E402
from simcat.hydro.bem import solve_case  # noqa: E402

HEMISPHERE_MESHES = ((7, 28), (10, 40), (14, 57))


def _hemisphere(n_polar: int, n_az: int, omega: np.ndarray, out: Path) -> tuple[np.ndarray, int]:
    """(A11, B11/omega, A33, B33/omega) at ``omega`` in Hulme's scale, (4, nw); the panel count."""
    from simcat.app.validate.closed_forms import _case, _env

    R = 5.0
    mesh = cf.hemisphere_mesh(R, n_polar, n_az)
    gdf = out / f"hemisphere_{len(mesh.faces)}.gdf"
    cf.write_gdf(mesh, gdf)
    raw = {"name": "bem_error_hemisphere", "environment": _env(),
           "bodies": [{"name": "h", "hull": {"type": "mesh", "file": str(gdf), "format": "gdf"},
                       "center_of_gravity": [0.0, 0.0, -0.5 * R], "radii_of_gyration": [2.0, 2.0, 2.0]}],
           "mesh": {"panel_size": 2 * np.pi * R / n_az, "symmetry": True},
           "hydrodynamics": {"omega": [float(w) for w in omega], "headings": [0.0], "infinite_frequency": False}}
    db = solve_case(_case(raw, out))
    scale = cf.RHO * 2 / 3 * np.pi * R**3
    q = np.array([db.added_mass[:, 0, 0], db.radiation_damping[:, 0, 0] / omega,
                  db.added_mass[:, 2, 2], db.radiation_damping[:, 2, 2] / omega]) / scale
    return q, len(mesh.faces)


def hemisphere(out: Path) -> dict[str, object]:
    """Observed orders (4, nw) and the coverage of the Hulme comparison (A11, B11 at five K)."""
    omega = np.sqrt(cf.HULME_SURGE_K * cf.G / 5.0)
    solved = [_hemisphere(*m, omega, out) for m in HEMISPHERE_MESHES]
    q = [s[0] for s in solved]
    ratios = [np.sqrt(solved[i + 1][1] / solved[i][1]) for i in range(2)]   # h ~ 1/sqrt(panels)
    ratio = float(np.mean(ratios))
    order = observed_order(*q, ratio=ratio)
    estimate = SAFETY_FACTOR * richardson_error(q[1], q[2], ratio=ratios[1])[:2]
    true = q[1][:2] - np.array([cf.HULME_SURGE_A, cf.HULME_SURGE_B])
    covered = np.abs(true) <= np.abs(estimate)
    return {"panels": [s[1] for s in solved], "ratios": ratios, "order": order,
            "estimate": estimate, "true": true, "coverage": float(covered.mean())}


def _significant(value: np.ndarray, axis: int) -> np.ndarray:
    peak = np.max(np.abs(value), axis=axis)
    return peak > 1e-3 * peak.max()


def barge(panel_size: float = 3.0) -> dict[str, object]:
    """Coverage of the estimate (from h, h/sqrt(2)) of the barge's A, B and F errors."""
    case = load_case(ROOT / "cases" / "newman_hinged_barge_mode.toml")
    case = dataclasses.replace(case, mesh=dataclasses.replace(case.mesh, panel_size=panel_size),
                               hydrodynamics=dataclasses.replace(case.hydrodynamics,
                                                                 omega=np.linspace(0.2, 2.0, 13),
                                                                 infinite_frequency=False))
    cases = [case, refined_case(case), refined_case(refined_case(case))]
    dbs = [solve_case(c) for c in cases]
    r = [effective_ratio(cases[i], cases[i + 1]) for i in range(2)]
    out: dict[str, object] = {"panel_sizes": [c.mesh.panel_size for c in cases], "ratios": r}
    shares, orders = [], []
    for q in ("added_mass", "radiation_damping", "excitation_force"):
        v = [getattr(db, q) for db in dbs]
        if q != "excitation_force":
            v = [np.diagonal(x, axis1=1, axis2=2) for x in v]          # (nw, n)
        else:
            v = [np.moveaxis(x, 1, 0).reshape(x.shape[1], -1) for x in v]   # (nw, nb n)
        keep = _significant(v[0], 0)
        est = SAFETY_FACTOR * richardson_error(v[0], v[1], ratio=r[0])
        truth = v[0] - (v[2] - richardson_error(v[1], v[2], ratio=r[1]))
        covered = (np.abs(truth) <= np.abs(est))[:, keep]
        out[q] = float(covered.mean())
        shares.append(covered.ravel())
        orders.append(np.nanmedian(observed_order(*v, ratio=float(np.mean(r)))[:, keep]))
    out["coverage"] = float(np.concatenate(shares).mean())
    out["median_order"] = orders
    return out


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        h = hemisphere(Path(tmp))
    print(f"hemisphere: panels {h['panels']}, h ratios {np.round(h['ratios'], 3)}")
    for name, row in zip(("A11", "B11", "A33", "B33"), h["order"], strict=True):   # type: ignore[call-overload]
        print(f"  observed order {name}: {np.round(row, 2)}")
    print(f"  Hulme A11, B11 (10x40 mesh): true error {np.round(h['true'], 4).tolist()}")
    print(f"                               estimate   {np.round(h['estimate'], 4).tolist()}")
    print(f"  coverage {100 * h['coverage']:.0f} %")   # type: ignore[operator]
    b = barge()
    print(f"barge: panel sizes {np.round(b['panel_sizes'], 3)}, h ratios {np.round(b['ratios'], 3)}; "
          f"coverage A {100 * b['added_mass']:.0f} %, "  # type: ignore[operator]
          f"B {100 * b['radiation_damping']:.0f} %, F {100 * b['excitation_force']:.0f} %, "  # type: ignore[operator]
          f"all {100 * b['coverage']:.0f} %; median observed order A, B, F "  # type: ignore[operator]
          f"{np.round(b['median_order'], 2)}")
    order = np.asarray(h["order"], dtype=float)
    figures = {"hemisphere": {"panels": {str(i): n for i, n in enumerate(h["panels"])},  # type: ignore[call-overload]
                              "coverage": float(h["coverage"]),  # type: ignore[arg-type]
                              "order_A11": {"min": float(np.nanmin(order[0])), "max": float(np.nanmax(order[0]))}},
               "barge": {"ratios": {str(i): float(x) for i, x in enumerate(b["ratios"])},  # type: ignore[call-overload]
                         "coverage": {"all" if q == "coverage" else q: float(b[q])  # type: ignore[arg-type]
                                      for q in ("added_mass", "radiation_damping", "excitation_force", "coverage")},
                         "panel_sizes": {str(i): float(x) for i, x in enumerate(b["panel_sizes"])}}}  # type: ignore[call-overload]
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()

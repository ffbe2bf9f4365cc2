"""Mean drift: near field on each body against the far field and the closed form, two meshes.

Prints
1. the fixed bottom-mounted cylinder (R = 5 m, h = 10 m): MacCamy-Fuchs closed form, the
   near field (pressure integration), Capytaine's far field and the control surface on 1.0 m
   and 0.6 m panels;
2. the twin barges of cases/catamaran_tow.toml (free floating, configuration "twin") in head,
   quartering and beam seas on 6 m and 3 m panels: surge, sway and yaw drift of each barge, their
   sum (yaw about the global z axis) and the far-field total, with the error relative to the
   largest far-field force of the heading, by pressure integration and by control surface;
3. the cost of the drift post-processing beside the BEM alone (3 m panels).

The figures are also written to validation/out/drift_near_far.json (validation/figures_out.py):
``cylinder.<h>.<omega>.<method>.{value, error}`` (kN/m^2; error a fraction of the closed form),
``barges.<h>.<method>.<heading>.{error, error_yaw, <omega>.<column>}`` (errors fractions,
forces kN/m^2, yaw MN m/m^2) and ``cost.{bem, bem_drift, ratio}`` (s); ``h_3_0`` is 3.0 m
panels, ``w0_90`` 0.90 rad/s, ``beta_135`` a heading of 135 deg.

Run: PYTHONPATH=. python validation/drift_near_far.py   (about 7 minutes on two shared cores)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from conftest import shipped_case  # noqa: E402
from figures_out import write_figures  # noqa: E402
from test_drift import _bottom_mounted_cylinder  # noqa: E402

from simcat.freqdomain.solve import solve_rao  # noqa: E402
from simcat.hydro.bem import solve_case  # noqa: E402
from simcat.hydro.drift import drift_operator, far_field_drift, mean_drift  # noqa: E402
from simcat.hydro.drift_reference import fixed_cylinder_mean_drift  # noqa: E402

RHO, G = 1025.0, 9.81
FIGURES: dict = {"cylinder": {}, "barges": {}, "cost": {}}


def _key(prefix: str, value: float, decimals: int) -> str:
    """A JSON key without dots: _key("h_", 0.6, 1) -> "h_0_6"."""
    return prefix + f"{value:.{decimals}f}".replace(".", "_")


def cylinder() -> None:
    omega = np.array([0.6, 1.0, 1.4, 2.0])
    ref = fixed_cylinder_mean_drift(omega, radius=5.0, water_depth=10.0)
    print("1. fixed bottom-mounted cylinder R = 5 m, h = 10 m: F_x / A^2 [kN/m^2]")
    rows = {}
    for ps in (1.0, 0.6):
        solver, results, mesh = _bottom_mounted_cylinder(ps, omega)
        op = drift_operator(solver, results, omega=omega, heading=np.array([0.0]),
                            reference_points=np.zeros((1, 3)), rho=RHO, g=G)
        zero = np.zeros((1, omega.size, 6))
        rows[ps] = (mesh.nb_faces, mean_drift(op, zero)[0, :, 0],
                    far_field_drift(op, zero, omega=omega, heading=np.array([0.0]), water_depth=10.0,
                                    rho=RHO, g=G, kh_limit=False)[0, :, 0],
                    mean_drift(op, zero, method="control_surface")[0, :, 0])
    from simcat.conventions import wavenumber

    print(f"{'omega':>6} {'kh':>5} {'closed':>8} " + " ".join(
        f"{'near ' + str(ps):>14} {'far ' + str(ps):>14} {'surface ' + str(ps):>14}" for ps in rows))
    for i, w in enumerate(omega):
        kh = float(wavenumber(w, 10.0)) * 10.0
        cells = []
        for ps, (_, near, far, surface) in rows.items():
            row = FIGURES["cylinder"].setdefault(_key("h_", ps, 1), {}).setdefault(_key("w", w, 2), {})
            row["closed"] = ref[i] / 1e3
            row["kh"] = kh
            for name, value in (("near", near), ("far", far), ("surface", surface)):
                row[name] = {"value": value[i] / 1e3, "error": value[i] / ref[i] - 1}
            for value in (near, far, surface):
                cells.append(f"{value[i] / 1e3:7.2f} ({100 * (value[i] / ref[i] - 1):+5.1f}%)")
        print(f"{w:6.2f} {kh:5.2f} {ref[i] / 1e3:8.2f} " + " ".join(f"{c:>14}" for c in cells))
    print("   panels:", {ps: r[0] for ps, r in rows.items()})


def twin_barges() -> None:
    omega = [0.3, 0.5, 0.7, 0.9, 1.1]
    print("\n2. twin barges (catamaran_tow, twin, free floating): drift per unit amplitude^2")
    print("   surge, sway [kN/m^2], yaw [MN m/m^2]; sum = both barges (yaw about global z); "
          "err = (sum - far) / max|far force| of the heading")
    for ps in (6.0, 3.0):
        case = shipped_case("catamaran_tow", {}, mesh={"panel_size": ps, "symmetry": True},
                            hydrodynamics={"omega": omega, "headings": [180.0, 135.0, 90.0],
                                           "mean_drift": True, "infinite_frequency": False})
        db = solve_case(case, "twin")
        rao = solve_rao(db)
        far = rao.mean_drift_far_field
        for label, near in (("pressure integration", rao.mean_drift_pressure),
                            ("control surface", rao.mean_drift_control_surface)):
            _table(db, omega, ps, label, near, far)


def _table(db, omega, ps, label, near, far) -> None:
    """One table: each barge, their sum and the far field, per heading."""
    total = np.zeros_like(far)
    for i, b in enumerate(db.bodies):
        f = near[:, :, 6 * i:6 * i + 6]
        x, y = b.reference_point[:2]
        total[..., 0] += f[..., 0]
        total[..., 1] += f[..., 1]
        total[..., 2] += f[..., 5] + x * f[..., 1] - y * f[..., 0]
    print(f"\n   panel size {ps} m, {label}")
    method = FIGURES["barges"].setdefault(_key("h_", ps, 1), {}).setdefault(label.split()[0], {})
    for m, beta in enumerate(np.rad2deg(db.heading)):
        scale = np.abs(far[m, :, :2]).max()
        record = method[f"beta_{beta:.0f}"] = {}
        print(f"   heading {beta:.0f} deg")
        print(f"   {'omega':>5} | {'barge1 x':>9} {'y':>9} {'yaw':>8} | {'barge2 x':>9} {'y':>9} {'yaw':>8} |"
              f" {'sum x':>9} {'far x':>9} {'sum y':>9} {'far y':>9} {'sum yaw':>8} {'far yaw':>8} | err x, y")
        for k, w in enumerate(omega):
            b1, b2 = near[m, k, :6], near[m, k, 6:]
            ex = (total[m, k, 0] - far[m, k, 0]) / scale
            ey = (total[m, k, 1] - far[m, k, 1]) / scale
            record[_key("w", w, 2)] = {
                "barge1_x": b1[0] / 1e3, "barge1_y": b1[1] / 1e3, "barge1_yaw": b1[5] / 1e6,
                "barge2_x": b2[0] / 1e3, "barge2_y": b2[1] / 1e3, "barge2_yaw": b2[5] / 1e6,
                "sum_x": total[m, k, 0] / 1e3, "far_x": far[m, k, 0] / 1e3, "sum_y": total[m, k, 1] / 1e3,
                "far_y": far[m, k, 1] / 1e3, "sum_yaw": total[m, k, 2] / 1e6, "far_yaw": far[m, k, 2] / 1e6,
                "error_x": ex, "error_y": ey}
            print(f"   {w:5.2f} | {b1[0] / 1e3:9.1f} {b1[1] / 1e3:9.1f} {b1[5] / 1e6:8.2f} |"
                  f" {b2[0] / 1e3:9.1f} {b2[1] / 1e3:9.1f} {b2[5] / 1e6:8.2f} |"
                  f" {total[m, k, 0] / 1e3:9.1f} {far[m, k, 0] / 1e3:9.1f} {total[m, k, 1] / 1e3:9.1f}"
                  f" {far[m, k, 1] / 1e3:9.1f} {total[m, k, 2] / 1e6:8.2f} {far[m, k, 2] / 1e6:8.2f} |"
                  f" {100 * ex:+6.1f}% {100 * ey:+6.1f}%")
        err = np.abs(total[m, :, :2] - far[m, :, :2]).max() / scale
        # yaw against the force scale times a lever of 50 m (half the barge length): the yaw
        # drift is zero by symmetry in head and beam seas
        err_yaw = np.abs(total[m, :, 2] - far[m, :, 2]).max() / (50.0 * scale)
        record["error"], record["error_yaw"] = err, err_yaw
        print(f"   max |sum - far| / max |far| (surge, sway): {100 * err:.1f} %; yaw (/ 50 m max|far|): "
              f"{100 * err_yaw:.1f} %")


def cost() -> None:
    omega = [0.5, 0.9]
    timings = {}
    for drift in (False, True):
        case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 3.0, "symmetry": True},
                            hydrodynamics={"omega": omega, "headings": [180.0, 135.0, 90.0],
                                           "mean_drift": drift, "infinite_frequency": False})
        t0 = time.perf_counter()
        solve_case(case, "twin")
        timings[drift] = time.perf_counter() - t0
    FIGURES["cost"] = {"bem": timings[False], "bem_drift": timings[True], "ratio": timings[True] / timings[False]}
    print(f"\n3. cost, twin barges on 3 m panels, 2 frequencies x (12 DOFs + 3 headings): BEM alone "
          f"{timings[False]:.1f} s, BEM + drift {timings[True]:.1f} s (ratio {timings[True] / timings[False]:.2f})")


if __name__ == "__main__":
    cylinder()
    twin_barges()
    cost()
    print(f"wrote {write_figures(__file__, FIGURES)}")

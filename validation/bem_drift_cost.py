"""Cost of ``[hydrodynamics] mean_drift = true`` beside the same BEM without it (issue 31 item 2).

The twin barges (cases/catamaran_tow.toml, configuration twin, two planes of symmetry) at a few
frequencies and three headings, in one run:

1. ``solve_case`` without and with the mean drift: the ratio of the wall times;
2. the drift operator alone, rebuilt from the same solved problems: the panel fields by the
   mesh's symmetry (simcat.hydro.drift_fields.green_fields, what the BEM runs) against the
   plain evaluation on every panel (direct_fields, the evaluation before issue 31), with and
   without the control surfaces, and the number of field points per hull panel (each point
   costs one row of the Green function, as a collocation point of the BEM's own matrix does).

Run: ``OMP_NUM_THREADS=1 python validation/bem_drift_cost.py [panel_size] [n_frequencies]``
(defaults 3 m, 2 frequencies; one BLAS thread, wall times of one run each after a warm-up solve).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]   # this checkout's simcat and test fixtures

from conftest import shipped_case  # noqa: E402

from simcat.hydro import drift_fields  # noqa: E402
from simcat.hydro.bem import prepare_bem, solve_case  # noqa: E402
from simcat.hydro.blocks import block_problems, solve_problems  # noqa: E402
from simcat.hydro.drift import drift_operator  # noqa: E402
from simcat.hydro.green import bem_solver  # noqa: E402


def _case(panel: float, omega: list[float], drift: bool):
    return shipped_case("catamaran_tow", {}, mesh={"panel_size": panel, "symmetry": True},
                        hydrodynamics={"omega": omega, "headings": [180.0, 135.0, 90.0],
                                       "mean_drift": drift, "infinite_frequency": False})


def _timed(f, *args, **kwargs) -> tuple[object, float]:
    t0 = time.perf_counter()
    out = f(*args, **kwargs)
    return out, time.perf_counter() - t0


def main(panel: float = 3.0, n_omega: int = 2) -> None:
    from threadpoolctl import threadpool_limits

    omega = list(np.linspace(0.5, 0.9, n_omega)) if n_omega > 1 else [0.7]
    with threadpool_limits(limits=1):
        solve_case(_case(panel, omega[:1], False), "twin")   # warm-up: imports, tabulation, meshing caches
        _, t_bem = _timed(solve_case, _case(panel, omega, False), "twin")
        _, t_both = _timed(solve_case, _case(panel, omega, True), "twin")
        print(f"twin barges, {panel} m panels, {len(omega)} frequencies x (12 DOFs + 3 headings), one BLAS thread")
        print(f"1. BEM alone {t_bem:.1f} s, BEM + mean drift {t_both:.1f} s: ratio {t_both / t_bem:.2f} "
              "(issue 31 target <= 1.5)")
        case = _case(panel, omega, True)
        setup, bodies = prepare_bem(case, "twin")
        solver = bem_solver()
        results = solve_problems(block_problems(setup, setup.omega), solver, keep_details=True)
        kw = dict(omega=setup.omega, heading=setup.heading, rho=setup.rho, g=setup.g,
                  reference_points=np.array([b.reference_point for b in bodies]))
        counted: list[int] = []
        fast = drift_fields.green_fields

        def counting(green, sigma, points, mesh, gf):
            counted.append(len(points))
            return fast(green, sigma, points, mesh, gf)

        drift_fields.green_fields = counting
        try:
            _, t_sym = _timed(drift_operator, solver, results, **kw)
            _, t_sym_pi = _timed(drift_operator, solver, results, control_surface=False, **kw)
            drift_fields.green_fields = drift_fields.direct_fields
            _, t_plain = _timed(drift_operator, solver, results, **kw)
            _, t_plain_pi = _timed(drift_operator, solver, results, control_surface=False, **kw)
        finally:
            drift_fields.green_fields = fast
    n_hull = int(setup.body.mesh.nb_faces)
    per_freq, hull_wl = counted[0], counted[len(omega)]    # the first build's, the one without surfaces
    print(f"2. drift operator from the same problems ({n_hull} hull panels, {per_freq} field points a "
          f"frequency: {per_freq / n_hull:.1f} per hull panel; hull centres and waterline {hull_wl})")
    print(f"   fields by symmetry: {t_sym:.1f} s ({t_sym_pi:.1f} s without the control surfaces); "
          f"on every panel: {t_plain:.1f} s ({t_plain_pi:.1f} s); speed-up {t_plain / t_sym:.1f}x")
    print(f"   BEM alone + drift operator without control surfaces: ratio {(t_bem + t_sym_pi) / t_bem:.2f}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(float(args[0]) if args else 3.0, int(args[1]) if len(args) > 1 else 2)

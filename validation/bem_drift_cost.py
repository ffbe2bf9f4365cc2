"""Cost of ``[hydrodynamics] mean_drift = true`` beside the same BEM without it (issue 31 item 2).

The twin barges (cases/catamaran_tow.toml, configuration twin, two planes of symmetry) at a few
frequencies and three headings, in one run:

1. ``solve_case`` without and with the mean drift, alternated, ``repeats`` times each: the
   medians of the wall and CPU times (this process's) and their ratios (the issue's target:
   with / without <= 1.5);
2. the drift operator alone, rebuilt from the same solved problems: with the hull's velocity
   from the BEM's own matrix build (:mod:`simcat.hydro.hull_gradient`, what the BEM runs) and
   with the hull's gradient evaluated again (before), with and without the control surfaces,
   and the field points a frequency (each costs one row of the Green function, as a
   collocation point of the BEM's own matrix does).

Run: ``OMP_NUM_THREADS=1 python validation/bem_drift_cost.py [panel_size] [n_frequencies] [repeats]``
(defaults 3 m, 2 frequencies, 3 repeats; one BLAS thread, after a warm-up solve).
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


def _timed(f, *args, **kwargs) -> tuple[object, float, float]:
    """(result, wall s, CPU s of this process)."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = f(*args, **kwargs)
    return out, time.perf_counter() - t0, time.process_time() - c0


def main(panel: float = 3.0, n_omega: int = 2, repeats: int = 3) -> None:
    from threadpoolctl import threadpool_limits

    omega = list(np.linspace(0.5, 0.9, n_omega)) if n_omega > 1 else [0.7]
    with threadpool_limits(limits=1):
        solve_case(_case(panel, omega[:1], True), "twin")   # warm-up: imports, tabulation, meshing caches
        times: dict[bool, list[tuple[float, float]]] = {False: [], True: []}
        for _ in range(repeats):
            for drift in (False, True):
                times[drift].append(_timed(solve_case, _case(panel, omega, drift), "twin")[1:])
        wall = {d: float(np.median([t[0] for t in v])) for d, v in times.items()}
        cpu = {d: float(np.median([t[1] for t in v])) for d, v in times.items()}
        print(f"twin barges, {panel} m panels, {len(omega)} frequencies x (12 DOFs + 3 headings), one BLAS thread, "
              f"medians of {repeats}")
        print(f"1. BEM alone {wall[False]:.2f} s wall / {cpu[False]:.2f} s CPU, BEM + mean drift {wall[True]:.2f} s / "
              f"{cpu[True]:.2f} s: ratio {wall[True] / wall[False]:.2f} wall, {cpu[True] / cpu[False]:.2f} CPU "
              "(issue 31 target <= 1.5)")
        print("   each run (without, with) wall/CPU s: " + "; ".join(
            f"{a[0]:.2f}/{a[1]:.2f}, {b[0]:.2f}/{b[1]:.2f}" for a, b in zip(times[False], times[True], strict=True)))
        case = _case(panel, omega, True)
        setup, bodies = prepare_bem(case, "twin")
        solver, velocity = bem_solver(), {}
        results = solve_problems(block_problems(setup, setup.omega), solver, keep_details=True, velocity=velocity)
        kw = dict(omega=setup.omega, heading=setup.heading, rho=setup.rho, g=setup.g,
                  reference_points=np.array([b.reference_point for b in bodies]))
        counted: list[int] = []
        fast = drift_fields.green_fields

        def counting(green, sigma, points, mesh, gf):
            counted.append(len(points))
            return fast(green, sigma, points, mesh, gf)

        drift_fields.green_fields = counting
        try:
            t_kept = _timed(drift_operator, solver, results, hull_velocity=velocity, **kw)[2]
            t_kept_pi = _timed(drift_operator, solver, results, hull_velocity=velocity, control_surface=False, **kw)[2]
            t_eval = _timed(drift_operator, solver, results, **kw)[2]
            t_eval_pi = _timed(drift_operator, solver, results, control_surface=False, **kw)[2]
        finally:
            drift_fields.green_fields = fast
    n_hull = int(setup.body.mesh.nb_faces)
    per_freq, hull_wl, with_hull = counted[0], counted[len(omega)], counted[2 * len(omega)]
    print(f"2. drift operator from the same problems ({n_hull} hull panels): {per_freq} field points a frequency "
          f"({per_freq / n_hull:.2f} per hull panel; the hull's waterline alone {hull_wl}; {with_hull} with the "
          "hull's centres evaluated again)")
    print(f"   CPU s: hull velocity from the BEM's build {t_kept:.2f} ({t_kept_pi:.2f} without the control surfaces); "
          f"hull's gradient evaluated again {t_eval:.2f} ({t_eval_pi:.2f})")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(float(args[0]) if args else 3.0, int(args[1]) if len(args) > 1 else 2,
         int(args[2]) if len(args) > 2 else 3)

"""Benchmark: a sweep of the gap lid over 3 eps in one solve against 3 separate solves, in one run.

The twin barges of cases/catamaran_tow_gap_lid.toml (976 hull panels, 448 lid panels over the
41 m gap, nested xOz + yOz symmetry, 347.8 m water depth, 3 headings, 11 probes) at a few
frequencies. Per frequency, alternately:

- sweep: :func:`simcat.hydro.gaplid.solve_frequency` with eps = (0, 0.02, 0.05): the influence
  matrices S, K built once, one LU per eps;
- separate: the same with one eps at a time, three times, each on a new Capytaine solver
  (whose engine would otherwise hand back its cached matrices);
- Capytaine without lid: ``BEMSolver().solve_all`` of the 12 radiation and 3 diffraction
  problems of the hulls alone (simcat's path without a lid), for scale.

Prints the median wall time per frequency of each, the ratios, and the largest relative
difference between the sweep's and the separate solves' coefficients (the finite-depth
Green function's run-to-run noise, ~1e-5: each separate solve has a solver of its own).
Usage::

    python validation/gap_lid_sweep_benchmark.py [--omega 0.6 0.95 1.3] [--repeats 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import load_case  # noqa: E402
from simcat.conventions import heading_to_rad  # noqa: E402
from simcat.hydro.bem import _join, build_bem_model, find_symmetry  # noqa: E402
from simcat.hydro.bodies import configuration_bodies  # noqa: E402
from simcat.hydro.gaplid import configuration_lid, direct_model, probe_points, solve_frequency  # noqa: E402

EPS = (0.0, 0.02, 0.05)


def main() -> None:
    import capytaine as cpt

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--omega", type=float, nargs="+", default=[0.6, 0.95, 1.3])
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    case = load_case(ROOT / "cases" / "catamaran_tow_gap_lid.toml")
    env = case.environment
    bodies = configuration_bodies(case, "twin")
    model = build_bem_model(case, bodies, symmetry=True)
    plain = build_bem_model(case, bodies, symmetry=False)
    hull = _join([m for b in bodies for m in b.meshes])
    lid = configuration_lid(case, "twin")
    planes = find_symmetry(hull, lid.mesh)
    dm = direct_model(plain.body, hull, lid, planes)
    probes = probe_points(case, lid)
    heading = heading_to_rad(case.hydrodynamics.heading)
    common = dict(headings=heading, weight=lid.weight, depth=env.water_depth, rho=env.rho, g=env.g,
                  probes=probes)
    times: dict[str, list[float]] = {"sweep": [], "separate": [], "capytaine": []}
    worst = 0.0
    for _ in range(args.repeats):
        for w in args.omega:
            t0 = time.perf_counter()
            sweep = solve_frequency(dm, omega=w, epsilons=EPS, solver=cpt.BEMSolver(), **common)
            t1 = time.perf_counter()
            separate = [solve_frequency(dm, omega=w, epsilons=[e], solver=cpt.BEMSolver(), **common)
                        for e in EPS]
            t2 = time.perf_counter()
            kw = dict(body=model.body, water_depth=env.water_depth, rho=env.rho, g=env.g, omega=w)
            problems = [cpt.RadiationProblem(**kw, radiating_dof=d) for d in model.body.dofs]
            problems += [cpt.DiffractionProblem(**kw, wave_direction=b) for b in heading]
            cpt.BEMSolver().solve_all(problems, progress_bar=False)
            t3 = time.perf_counter()
            times["sweep"].append(t1 - t0)
            times["separate"].append(t2 - t1)
            times["capytaine"].append(t3 - t2)
            for e, one in enumerate(separate):
                for key in ("radiation_force", "diffraction_force", "diffraction_elevation"):
                    a, b = getattr(sweep, key)[e], getattr(one, key)[0]
                    worst = max(worst, float(np.abs(a - b).max() / np.abs(b).max()))
    # the same matrices (one solver: its engine's cache): the sweep equals the separate solves
    same = cpt.BEMSolver()
    sweep = solve_frequency(dm, omega=args.omega[0], epsilons=EPS, solver=same, **common)
    exact = max(float(np.abs(sweep.radiation_force[e] - solve_frequency(
        dm, omega=args.omega[0], epsilons=[x], solver=same, **common).radiation_force[0]).max())
        for e, x in enumerate(EPS))
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"twin barges: {len(dm.hull_index)} hull + {len(dm.lid_index)} lid panels, symmetry "
          f"{'+'.join(planes)}, {len(heading)} headings, {len(probes)} probes, "
          f"omega {args.omega} rad/s, {args.repeats} repeats")
    print(f"{'path':<44}{'median [s] per frequency':>26}")
    print(f"{'sweep: 3 eps, matrices built once':<44}{med['sweep']:>26.2f}")
    print(f"{'separate: 3 solves of 1 eps':<44}{med['separate']:>26.2f}")
    print(f"{'Capytaine, hulls alone (no lid)':<44}{med['capytaine']:>26.2f}")
    print(f"separate / sweep: {med['separate'] / med['sweep']:.2f}x; "
          f"sweep / Capytaine without lid: {med['sweep'] / med['capytaine']:.2f}x")
    print(f"largest relative difference, sweep vs separate solves: {worst:.1e} (each a new solver: the "
          "finite-depth Green function's run-to-run noise, amplified next to the sharp gap modes)")
    print(f"on the same matrices (one solver) the sweep's radiation forces equal the separate solves': "
          f"largest difference {exact:.1e} N/m")


if __name__ == "__main__":
    main()

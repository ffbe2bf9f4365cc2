"""The control surfaces' quadrature: field points against the control-surface drift (issue 31).

The field on a control surface is smooth on the scale of the waves and of the surface's distance
from the hull, so its quadrature need not follow the hull's panels. For the twin barges
(cases/catamaran_tow.toml, 3 m panels, omega = 0.5, 0.9, 1.4 rad/s, three headings) and a
freely floating hemisphere (R = 4 m, 288 panels, head waves, omega = 0.6, 1.0, 1.5) the BEM is
solved once and the control-surface forms rebuilt with each rule:

- ``panel``: today's rule before issue 31 item 2 (panel centres, the hull's panel side or
  lambda / 12, free-surface cells of half the panel);
- Gauss rules ``q`` points per side on panels of at most lambda / w and m times the surface's
  clearance c from the hull (:data:`simcat.hydro.drift_control.SURFACE_ORDER`,
  ``SURFACE_WAVE_PANELS``, ``SURFACE_MARGIN_PANELS``), free-surface cells of f hull panels
  (``FREE_SURFACE_STEP``) with G Gauss points a side (``FREE_SURFACE_ORDER``; 1: the centres);
- the reference: Gauss 4 x 4 on panels of at most lambda / 8 and half the clearance (16 points
  where the panel rule had one or two), free-surface cells of a quarter hull panel, 2 x 2 each.

For each rule: the field points per frequency (control surfaces, their waterline and the free
surface; the hull's are the BEM's own), the CPU time of the drift operator, and the largest
difference from the reference over the headings, frequencies and entries of each DOF's form
(twin barges; relative to that DOF's largest entry) or of the drift of the free-floating RAO
(hemisphere; relative to that DOF's largest), for surge, sway and yaw (the flux) and heave, roll
and pitch (the flux and the free surface) apart.

Run: ``OMP_NUM_THREADS=1 python validation/drift_surface_convergence.py`` (about 3 minutes on
one core); output in validation/out/drift_surface_convergence.txt, quoted in docs/drift.md.
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from conftest import shipped_case  # noqa: E402

from simcat.hydro import drift_control, drift_fields  # noqa: E402
from simcat.hydro.bem import prepare_bem  # noqa: E402
from simcat.hydro.blocks import block_problems, solve_problems  # noqa: E402
from simcat.hydro.drift import drift_operator, mean_drift  # noqa: E402
from simcat.hydro.green import bem_solver  # noqa: E402

RULES = {   # name: (order, panels per wave, panels per clearance, free-surface cell / hull panel, its order)
    "reference": (4, 8.0, 0.5, 0.25, 2),
    "panel (before)": None,
    "Gauss 3, lambda/4, 1 c": (3, 4.0, 1.0, 0.5, 1),
    "Gauss 4, lambda/2, 2 c": (4, 2.0, 2.0, 0.5, 1),
    "Gauss 4, lambda/2, 2 c, fs 1 x G2": (4, 2.0, 2.0, 1.0, 2),
    "Gauss 4, lambda/2, 2 c, fs 2 x G2": (4, 2.0, 2.0, 2.0, 2),
    "Gauss 4, lambda/2, 2 c, fs 2 x G3": (4, 2.0, 2.0, 2.0, 3),
    "Gauss 5, lambda/2, 3 c, fs 2 x G3": (5, 2.0, 3.0, 2.0, 3),
}
HORIZONTAL, VERTICAL = (0, 1, 5), (2, 3, 4)


@contextlib.contextmanager
def rule(spec):
    """The drift's control-surface rule set to ``spec`` (None: the panel rule before)."""
    names = ("SURFACE_ORDER", "SURFACE_WAVE_PANELS", "SURFACE_MARGIN_PANELS", "FREE_SURFACE_STEP",
             "FREE_SURFACE_ORDER")
    keep = [getattr(drift_control, n) for n in names]
    if spec is None:     # panel centres, min(h, lambda / 12), free surface at half of that
        spec = (1, 12.0, 0.5, 0.5, 1)
    for n, v in zip(names, spec, strict=True):
        setattr(drift_control, n, v)
    try:
        yield
    finally:
        for n, v in zip(names, keep, strict=True):
            setattr(drift_control, n, v)


def _counted(build):
    """(operator, field points a frequency, CPU seconds) of ``build()``."""
    counted: list[int] = []
    fast = drift_fields.green_fields

    def counting(green, sigma, points, mesh, gf):
        counted.append(len(points))
        return fast(green, sigma, points, mesh, gf)

    drift_fields.green_fields = counting
    try:
        t0 = time.process_time()
        op = build()
        return op, counted[0], time.process_time() - t0
    finally:
        drift_fields.green_fields = fast


def _errors(values: dict[str, np.ndarray]) -> dict[str, tuple[float, float]]:
    """Per rule: the largest difference from the reference (DOFs on the last axis), each DOF's
    relative to its largest reference value: (surge, sway, yaw), (heave, roll, pitch); a DOF
    whose reference is below 1e-6 of the largest force (or moment) is left out (zero by symmetry)."""
    ref = values["reference"].reshape(-1, values["reference"].shape[-1])
    scale = np.nanmax(np.abs(ref), axis=0)
    kind = np.arange(ref.shape[1]) % 6 < 3
    largest = {k: np.nanmax(scale[kind == k]) for k in (True, False)}
    out = {}
    for name, v in values.items():
        v = v.reshape(ref.shape)
        rel = []
        for dofs in (HORIZONTAL, VERTICAL):
            worst = 0.0
            for i in (i for i in range(ref.shape[1]) if i % 6 in dofs):
                if scale[i] > 1e-6 * largest[bool(kind[i])]:
                    worst = max(worst, float(np.nanmax(np.abs(v[:, i] - ref[:, i])) / scale[i]))
            rel.append(worst)
        out[name] = (rel[0], rel[1])
    return out


def twin_barges() -> None:
    omega = [0.5, 0.9, 1.4]
    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 3.0, "symmetry": True},
                        hydrodynamics={"omega": omega, "headings": [180.0, 135.0, 90.0],
                                       "mean_drift": True, "infinite_frequency": False})
    setup, _ = prepare_bem(case, "twin")
    solver, velocity = bem_solver(), {}
    results = solve_problems(block_problems(setup, setup.omega), solver, keep_details=True, velocity=velocity)
    kw = dict(omega=setup.omega, heading=setup.heading, rho=setup.rho, g=setup.g,
              reference_points=setup.reference_points, hull_velocity=velocity)
    forms, rows = {}, {}
    for name, spec in RULES.items():
        with rule(spec):
            op, points, cpu = _counted(lambda: drift_operator(solver, results, **kw))
        forms[name] = np.moveaxis(op.control_surface, 2, -1)                        # the DOF last
        rows[name] = (points, cpu)
    _print("twin barges, 976 panels, omega 0.5/0.9/1.4 rad/s, 3 headings: the control-surface forms",
           rows, _errors(forms))


def hemisphere() -> None:
    import capytaine as cpt

    sys.path.insert(0, str(ROOT / "validation"))
    import drift_convergence

    drift_convergence.OMEGA = np.array([0.6, 1.0, 1.5])
    mesh = cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(24, 24)).immersed_part()
    captured: dict = {}
    plain = drift_convergence.drift_operator

    def capture(solver, results, **kw):
        captured.update(solver=solver, results=results, kw=kw)
        return plain(solver, results, **kw)

    drift_convergence.drift_operator = capture
    try:
        _, motion = drift_convergence.free_floating(mesh)
    finally:
        drift_convergence.drift_operator = plain
    drift, rows = {}, {}
    for name, spec in RULES.items():
        with rule(spec):
            op, points, cpu = _counted(lambda: plain(captured["solver"], captured["results"], **captured["kw"]))
        drift[name] = mean_drift(op, motion, method="control_surface")[0]          # (nw, 6)
        rows[name] = (points, cpu)
    _print("hemisphere R = 4 m, 288 panels, omega 0.6/1.0/1.5 rad/s, head waves: the free-floating drift",
           rows, _errors(drift))


def _print(title: str, rows: dict, errors: dict) -> None:
    print(title)
    print(f"  {'rule':32s} {'points/freq':>11s} {'drift CPU s':>11s} {'surge/sway/yaw':>15s} {'heave/roll/pitch':>17s}")
    for name, (points, cpu) in rows.items():
        h, v = errors[name]
        print(f"  {name:32s} {points:11d} {cpu:11.2f} {h:15.2e} {v:17.2e}")


if __name__ == "__main__":
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        twin_barges()
        hemisphere()

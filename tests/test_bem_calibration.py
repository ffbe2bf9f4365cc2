"""The BEM's time estimate calibrated on the machine (simcat.hydro.calibration).

The calibration logic on fabricated timings: timings made from known rates give those rates
back, and the estimate scales with the panels as the model says. No timing is asserted; the
probe itself runs once on a tiny case to check that it produces usable rates and that the
pipeline logs the measured time beside the estimate.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest

import simcat.hydro.calibration as calibration
from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.hydro.calibration import MachineRates, ProbeTimings, calibrate, calibrated_cost, estimate_seconds
from simcat.hydro.cost import estimate_bem_cost

TRUE = MachineRates(green_per_entry=6.0e-6, lu_per_cube=2.0e-10, per_problem=3.0e-3,
                    setup_per_panel=1.0e-5, fixed_per_panel=2.0e-3, probe_panels=400)


def _timings(rates: MachineRates, *, n0: int, p: int, problems: int = 3, frequencies: int = 4,
             lu_size: int = 400) -> ProbeTimings:
    """What a probe of n0 panels and p planes would measure on a machine of these rates
    (Capytaine 3.0 factorises K of one or two planes as two blocks of n0 / 2)."""
    build = rates.green_per_entry * n0 * n0 / 2**p + rates.lu_per_cube * (n0**3 if p == 0 else n0**3 / 4)
    return ProbeTimings(panels=n0, planes=p, first_solve=(build + rates.per_problem,) * frequencies,
                        later_solves=(rates.per_problem,) * ((problems - 1) * frequencies),
                        setup=frequencies * problems * rates.setup_per_panel * n0,
                        fixed=rates.fixed_per_panel * n0, problems=problems,
                        lu_seconds=rates.lu_per_cube * lu_size**3, lu_size=lu_size)


@pytest.mark.parametrize("p", [0, 1, 2])
def test_fabricated_timings_give_their_rates_back(p):
    got = calibrate(_timings(TRUE, n0=400, p=p))
    for name in ("green_per_entry", "lu_per_cube", "per_problem", "setup_per_panel", "fixed_per_panel"):
        assert getattr(got, name) == pytest.approx(getattr(TRUE, name), rel=1e-12), name
    assert got.probe_panels == 400


def test_estimate_follows_the_model_and_the_probe_reproduces_itself():
    """At the probe's own size the estimate is the probe's measured time; the Green function's
    share goes as n^2 / 2^p, the LU's as n^3 / 4 with planes (two blocks of n / 2, with one
    plane or two), the fixed share as n."""
    t = _timings(TRUE, n0=400, p=2)
    rates = calibrate(t)
    measured = sum(t.first_solve) + sum(t.later_solves) + t.setup + t.fixed
    assert estimate_seconds(rates, panels=400, planes=2, builds=4, problems=12) == pytest.approx(measured, rel=1e-12)
    green_only = MachineRates(green_per_entry=1e-6, lu_per_cube=0.0, per_problem=0.0, setup_per_panel=0.0)
    assert estimate_seconds(green_only, panels=2000, planes=1, builds=10, problems=0) == pytest.approx(
        10 * 1e-6 * 2000**2 / 2)
    lu_only = MachineRates(green_per_entry=0.0, lu_per_cube=1e-10, per_problem=0.0, setup_per_panel=0.0)
    assert estimate_seconds(lu_only, panels=2000, planes=2, builds=3, problems=0) == pytest.approx(
        3 * 1e-10 * 2000**3 / 4)
    assert estimate_seconds(lu_only, panels=2000, planes=0, builds=3, problems=0) == pytest.approx(
        3 * 1e-10 * 2000**3)
    fixed_only = MachineRates(green_per_entry=0.0, lu_per_cube=0.0, per_problem=0.0, setup_per_panel=0.0,
                              fixed_per_panel=1e-3)
    assert estimate_seconds(fixed_only, panels=976, planes=2, builds=102, problems=1527, n_jobs=2) == \
        pytest.approx(0.976)   # not shared between processes
    # two processes halve the frequency-wise work
    both = estimate_seconds(TRUE, panels=976, planes=2, builds=102, problems=1527)
    half = estimate_seconds(TRUE, panels=976, planes=2, builds=102, problems=1527, n_jobs=2)
    assert half == pytest.approx(TRUE.fixed_per_panel * 976 + (both - TRUE.fixed_per_panel * 976) / 2)


def test_timed_algebra_enters_the_estimate_as_the_model_says():
    """With L and a timed at the real size, each build adds L and each problem a; the rest of
    a problem (q - a0) is the probe's; a configuration solved from another's matrices
    (green = False) pays no Green function."""
    rates = MachineRates(green_per_entry=1e-6, lu_per_cube=5e-10, per_problem=3e-3, setup_per_panel=0.0,
                         probe_panels=400, probe_algebra=1e-3)
    base = dict(panels=976, planes=2, builds=10, problems=150)
    got = estimate_seconds(rates, **base, algebra=(0.2, 0.01))
    green = 10 * 1e-6 * 976**2 / 4
    assert got == pytest.approx(green + 10 * 0.2 + 150 * (2e-3 + 0.01), rel=1e-12)
    assert estimate_seconds(rates, **base, algebra=(0.2, 0.01), green=False) == pytest.approx(
        got - green, rel=1e-12)


def test_time_algebra_times_capytaines_structures(monkeypatch):
    """Positive, finite timings for each structure; a block above ALGEBRA_BLOCK is timed at
    that size (so no 16 n^2-byte matrix is built for a large mesh)."""
    for planes in (0, 1, 2):
        lu, la = calibration.time_algebra(120, planes)
        assert np.isfinite(lu) and lu > 0 and np.isfinite(la) and la > 0, planes
    monkeypatch.setattr(calibration, "ALGEBRA_BLOCK", 30)
    built = []
    real = np.random.default_rng

    class Recording:
        def __init__(self, seed):
            self.rng = real(seed)

        def standard_normal(self, shape):
            built.append(shape)
            return self.rng.standard_normal(shape)

    monkeypatch.setattr(calibration.np.random, "default_rng", Recording)
    lu, la = calibration.time_algebra(4 * 300, 2)    # blocks of 300, timed at 30
    assert np.isfinite(lu) and lu > 0 and np.isfinite(la) and la > 0
    assert max(np.prod(s) for s in built) == 4 * 30 * 30


def test_a_slower_machine_scales_the_estimate():
    """Timings twice as long everywhere: the calibrated estimate of any mesh doubles."""
    fast, slow = _timings(TRUE, n0=300, p=1), _timings(TRUE, n0=300, p=1)
    slow = ProbeTimings(panels=300, planes=1, first_solve=tuple(2 * x for x in fast.first_solve),
                        later_solves=tuple(2 * x for x in fast.later_solves), setup=2 * fast.setup,
                        fixed=2 * fast.fixed, problems=3, lu_seconds=2 * fast.lu_seconds, lu_size=400)
    for n in (488, 976, 5000):
        a = estimate_seconds(calibrate(fast), panels=n, planes=1, builds=102, problems=915)
        b = estimate_seconds(calibrate(slow), panels=n, planes=1, builds=102, problems=915)
        assert b == pytest.approx(2 * a, rel=1e-12), n


BOXES = {"name": "cal", "environment": {"water_depth": 50.0}, "mesh": {"panel_size": 2.0},
         "hydrodynamics": {"omega": [0.4, 0.8, 1.2, 1.6], "headings": [180.0]},
         "bodies": [{"name": "box", "hull": {"type": "box", "length": 20.0, "beam": 8.0, "draft": 2.0},
                     "center_of_gravity": [0.0, 0.0, -0.5], "radii_of_gyration": [2.5, 6.0, 6.0]}]}


def test_the_probe_measures_usable_rates_and_the_pipeline_reports_both(tmp_path, monkeypatch, caplog):
    """A tiny case with the calibration threshold lowered: the probe's rates are positive and
    finite, the estimate is logged as calibrated, and the measured time is logged beside it."""
    case = case_from_dict(BOXES, path=tmp_path / "cal.toml")
    monkeypatch.setattr(calibration, "_RATES", {})
    monkeypatch.setattr(calibration, "CALIBRATE_ABOVE", 0.0)
    caplog.set_level(logging.INFO, logger="simcat")
    Pipeline(case, tmp_path / "results.h5").database()
    (rates,) = calibration._RATES.values()
    for name in ("green_per_entry", "lu_per_cube", "per_problem", "setup_per_panel", "fixed_per_panel"):
        value = getattr(rates, name)
        assert np.isfinite(value) and value > 0, (name, value)
    assert "probe" in rates.source
    start = next(r.getMessage() for r in caplog.records if "BEM of" in r.getMessage())
    assert "calibrated on this machine" in start
    end = next(r.getMessage() for r in caplog.records if "BEM solved in" in r.getMessage())
    assert "measured/estimated" in end and "calibrated on this machine" in end and "peak memory +" in end
    # a second configuration of the same kind reuses the process's rates: no second probe
    again = calibrated_cost(case, None, estimate_bem_cost(case))
    assert again.calibration == rates.source and len(calibration._RATES) == 1


def test_small_bems_keep_the_default_rates(tmp_path):
    case = case_from_dict(BOXES, path=tmp_path / "cal.toml")
    cost = estimate_bem_cost(case)
    assert cost.seconds < calibration.CALIBRATE_ABOVE
    assert calibrated_cost(case, None, cost) is cost
    assert "default rates, not calibrated" in cost.describe()


def test_the_engine_keeps_one_frequency_of_nested_matrices():
    """Capytaine 3.0 caches NestedBlockCirculantMatrix.to_BlockCirculantMatrix (lru_cache of 128),
    keeping every frequency's S and K of a mesh with two planes of symmetry; simcat's engine
    (bem_solver) clears it at each new frequency: after 5 frequencies the cache holds those of
    the last one only (S and K), and the forces are Capytaine's own solver's."""
    import capytaine as cpt
    from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix

    from simcat.hydro.bem import _symmetric_capytaine_mesh
    from simcat.hydro.green import bem_solver
    from simcat.hydro.meshing import box_mesh

    mesh = _symmetric_capytaine_mesh(box_mesh(length=20.0, beam=8.0, draft=2.0, panel_size=2.0),
                                     ("xOz", "yOz"), "box")
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)), name="b")
    problems = [cpt.RadiationProblem(body=body, radiating_dof="Heave", omega=w) for w in (0.4, 0.7, 1.0, 1.3, 1.6)]
    cache = NestedBlockCirculantMatrix.to_BlockCirculantMatrix
    cache.cache_clear()
    ours = bem_solver().solve_all(problems, progress_bar=False)
    assert cache.cache_info().currsize <= 2
    cache.cache_clear()
    theirs = cpt.BEMSolver().solve_all(problems, progress_bar=False)
    assert cache.cache_info().currsize >= 2 * len(problems)   # the leak the engine avoids
    cache.cache_clear()
    for a, b in zip(ours, theirs, strict=True):   # deep water: no randomised Prony fit
        assert a.added_mass["Heave"] == pytest.approx(b.added_mass["Heave"], rel=1e-12)
        assert a.radiation_damping["Heave"] == pytest.approx(b.radiation_damping["Heave"], rel=1e-12)


def test_one_slowed_frequency_does_not_set_the_rates():
    """Another process stalls the probe at one of its four frequencies (10x): the medians keep
    the machine's rates."""
    t = _timings(TRUE, n0=400, p=2)
    stalled = ProbeTimings(**{**t.__dict__, "first_solve": (10 * t.first_solve[0],) + t.first_solve[1:],
                              "later_solves": t.later_solves[:-1] + (10 * t.later_solves[-1],)})
    got = calibrate(stalled)
    assert got.green_per_entry == pytest.approx(TRUE.green_per_entry, rel=1e-12)
    assert got.per_problem == pytest.approx(TRUE.per_problem, rel=1e-12)


@pytest.mark.parametrize("p", [0, 2])
def test_a_larger_probe_separates_the_builds_constant_from_its_cost_per_entry(p):
    """A build costs c + g n^2 / 2^p: timings of two probe sizes made from known c and g give
    them back, and the estimate at a third size is that build's time; from the small probe
    alone g would carry c and overestimate a large mesh (the case measured in finite depth:
    c = 60-90 ms of a 344-panel probe's 60-100 ms build)."""
    c, n0, n1, n = 0.07, 344, 976, 2000
    t = _timings(TRUE, n0=n0, p=p)
    large = _timings(TRUE, n0=n1, p=p)
    t = ProbeTimings(**{**t.__dict__, "first_solve": tuple(x + c for x in t.first_solve),
                        "large_panels": n1, "large_first": tuple(x + c for x in large.first_solve)})
    rates = calibrate(t)
    assert rates.green_per_entry == pytest.approx(TRUE.green_per_entry, rel=1e-9)
    assert rates.per_build == pytest.approx(c, rel=1e-9)
    builds_only = dataclasses.replace(rates, lu_per_cube=0.0, per_problem=0.0, setup_per_panel=0.0,
                                      fixed_per_panel=0.0, probe_algebra=0.0)
    assert estimate_seconds(builds_only, panels=n, planes=p, builds=10, problems=0) == pytest.approx(
        10 * (c + TRUE.green_per_entry * n * n / 2**p), rel=1e-9)
    alone = calibrate(ProbeTimings(**{**t.__dict__, "large_panels": 0, "large_first": ()}))
    assert alone.per_build == 0.0
    assert alone.green_per_entry == pytest.approx(TRUE.green_per_entry + c / (n0 * n0 / 2**p), rel=1e-9)

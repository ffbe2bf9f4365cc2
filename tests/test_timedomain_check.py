"""FD <-> TD checks, runs and the results file on the synthetic two-body system (exact fit)."""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest
from timedomain_synthetic import synthetic_system

from simcat.app.simulations import run_simulation
from simcat.post.check import irregular_checks, regular_checks, significant
from simcat.timedomain.case import CheckSpec, SeaSpec, SimulationSpec
from simcat.waves import regular_wave


@pytest.fixture(scope="module")
def system():
    return synthetic_system(headings_deg=(60.0, 90.0, 120.0))


def test_regular_steady_state_equals_rao(system) -> None:
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([5.0, 9.0, 14.0]), dt=0.1,
                     regular_duration=900.0)
    rows = regular_checks(system, spec)
    assert len(rows) > 40
    amp = np.array([r.error for r in rows if r.quantity.endswith(":amplitude")])
    ph = np.array([r.error for r in rows if r.quantity.endswith(":phase")])
    # the fit is exact and the hold compensated: what is left is the ramp's transient,
    # decayed by exp(-0.003 * 700) and spread over the fit window: < 1e-4 in practice,
    # 100 times inside the check's own tolerance of 1% and 2 deg
    assert np.abs(amp).max() < 1e-4
    assert np.abs(ph).max() < 1e-2
    assert all(r.passed for r in rows)


def test_regular_check_fails_when_the_models_differ(system) -> None:
    """A check that cannot fail is no check: 5% more mass in the TD model must be caught."""
    heavier = dataclasses.replace(system.model, mass=system.model.mass * 1.05)
    wrong = dataclasses.replace(system, model=heavier)
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([9.0]), dt=0.1, regular_duration=900.0)
    rows = regular_checks(wrong, spec)
    assert not all(r.passed for r in rows)


def test_reference_is_the_reciprocal_part_of_a_non_reciprocal_bem(system) -> None:
    """A BEM error that breaks reciprocity (B_ij != B_ji) cannot be followed by a symmetric,
    passive time-domain model: the check's FD side uses the symmetric part, the raw RAO moves,
    and the "BEM reciprocity" line reports by how much."""
    db = system.db
    n = db.n_dof
    rng = np.random.default_rng(3)
    skew = rng.normal(size=(n, n))
    skew = skew - skew.T                                     # antisymmetric: B + B^T unchanged
    peak = np.sqrt(np.abs(np.diagonal(db.radiation_damping, axis1=1, axis2=2)).max(axis=0))
    bump = 0.05 * skew * np.outer(peak, peak)
    bent = dataclasses.replace(system, db=db.replace(
        radiation_damping=db.radiation_damping + bump[None],
        added_mass=db.added_mass + 0.05 * skew[None] * np.abs(db.added_mass).max()))
    w, h = db.omega[[5, 20]], np.array([np.pi / 2])
    ref = system.frequency_response(w, h).motion
    np.testing.assert_allclose(bent.frequency_response(w, h, reciprocal=True).motion, ref,
                               rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert np.abs(bent.frequency_response(w, h).motion - ref).max() > 1e-3 * np.abs(ref).max()
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([9.0]), dt=0.1, regular_duration=900.0)
    rows = regular_checks(bent, spec)
    recip = [r for r in rows if r.test.endswith("BEM reciprocity")]
    assert len(recip) == 1 and recip[0].error > 1e-3 and np.isnan(recip[0].tolerance)
    assert all(r.passed for r in rows)
    assert max(abs(r.error) for r in rows if r.quantity.endswith(":amplitude")
               and not r.test.endswith("BEM reciprocity")) < 1e-4


def test_irregular_realisation_matches_fd_synthesis(system) -> None:
    sea = SeaSpec(kind="jonswap", heading=np.pi / 2, hs=2.0, tp=9.0, seed=5,
                  spreading=4.0, spreading_headings=np.deg2rad([60.0, 75.0, 90.0, 105.0, 120.0]))
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([9.0]), irregular=sea,
                     irregular_duration=2400.0, dt=0.1, ramp=100.0, settle=400.0)
    rows, rec = irregular_checks(system, spec)
    real = [r for r in rows if r.test.startswith("realisation")]
    std = [r for r in rows if r.test.startswith("irregular std")]
    assert len(real) >= 10
    # A(omega), B(omega) interpolated linearly between BEM frequencies 0.04 rad/s apart on the
    # FD side, the exact state space on the TD side: ~1e-3, target 2%
    assert max(r.error for r in real) < 5e-3
    # 0.5 h of record after the ramp, single-summation (ergodic) spread sea: the sample std
    # scatters by ~2% (one sigma) about sqrt(int |RAO|^2 S); the 3-h tolerance of 5% holds here
    assert max(abs(r.error) for r in std) < 0.05
    assert rec["td_motion"].shape == rec["fd_motion"].shape


def test_both_integrators_give_one_answer_in_irregular_waves(system) -> None:
    sea = SeaSpec(kind="pierson_moskowitz", heading=np.deg2rad(60.0), hs=1.5, tp=8.0, seed=2)
    t = np.arange(0.0, 300.0, 0.1)
    waves = sea.components(duration=300.0, dt=0.1)
    a = system.simulate(waves, t, integrator="linear", ramp_duration=50.0)
    b = system.simulate(waves, t, integrator="general", ramp_duration=50.0)
    scale = np.abs(a.response.motion).max(axis=0)
    np.testing.assert_allclose(b.response.motion / scale, a.response.motion / scale,
                               rtol=0, atol=1e-6)
    np.testing.assert_allclose(b.connector_force, a.connector_force, rtol=1e-6,
                               atol=1e-6 * np.abs(a.connector_force).max())


def test_significance_by_kind() -> None:
    names = ("a.surge", "a.heave", "a.roll", "a.pitch", "c.n.fx", "c.n.mz")
    # rotations count at an arm of 10 m, moments over it: pitch 1 rad ~ 10 m leads; a moment
    # zero by symmetry (1e-9 N m) is not compared with its own noise
    mask = significant(names, np.array([1.0, 0.001, 1e-3, 1.0, 5.0, 1e-9]), 0.02, length=10.0)
    np.testing.assert_array_equal(mask, [True, False, False, True, True, False])


def test_run_writes_the_results_layout_in_chunks(system, tmp_path) -> None:
    sea = SeaSpec(kind="regular", heading=np.pi / 2, height=2.0, period=8.0)
    spec = SimulationSpec(name="reg8", sea=sea, duration=200.0, dt=0.1, ramp=40.0,
                          integrator="linear")
    path = tmp_path / "results.h5"
    calls = []
    run_simulation(system, spec, path, chunk_steps=333, progress=lambda d, n: calls.append(d))
    assert len(calls) == int(np.ceil(2000 / 333))
    assert not (tmp_path / "partial" / "reg8.h5").exists()
    with h5py.File(path, "r") as f:
        g = f["simulations/reg8"]
        nt = 2001
        assert g["time"].shape == (nt,) and g["time"].attrs["units"] == "s"
        assert g["motion"].shape == (nt, 12)
        assert g["connector_force"].shape == (nt, 12)
        assert g["wave_elevation"].shape == (nt,)
        assert g.attrs["complete"] and g.attrs["period"] == 8.0 and g.attrs["heading"] == 90.0
        motion = g["motion"][()]
        eta = g["wave_elevation"][()]
        assert "std" in g["statistics"] and g["spectra/motion"].shape[1] == 12
    # chunking changes nothing: one chunk gives the same record to rounding
    whole = system.simulate(regular_wave(height=2.0, period=8.0, heading=np.pi / 2),
                            np.arange(0, 200.05, 0.1), ramp_duration=40.0)
    np.testing.assert_allclose(motion, whole.response.motion, rtol=0,
                               atol=1e-9 * np.abs(motion).max())
    np.testing.assert_allclose(eta, np.cos(2 * np.pi / 8.0 * whole.timepts), atol=1e-12)


def test_interrupted_run_keeps_what_it_finished(system, tmp_path) -> None:
    sea = SeaSpec(kind="regular", heading=np.pi / 2, height=2.0, period=8.0)
    spec = SimulationSpec(name="cut", sea=sea, duration=200.0, dt=0.1, ramp=40.0,
                          integrator="linear")
    path = tmp_path / "results.h5"

    def stop(done: int, total: int) -> None:
        if done >= 1000:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_simulation(system, spec, path, chunk_steps=500, progress=stop)
    with h5py.File(path, "r") as f:
        g = f["simulations/cut"]
        assert not g.attrs["complete"]
        assert g["time"].shape == (1001,) and g["time"][-1] == pytest.approx(100.0)
        assert np.all(np.isfinite(g["motion"][()]))

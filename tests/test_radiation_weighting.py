"""The response weighting of the radiation fit: its linear algebra and its motion metric.

The metric W(omega) of :func:`simcat.radiation.metric.response_metric` claims that an error dK
of the kernel changes the motions by W dK (relative, conjugated); checked here against the
motions solved with the perturbed coefficients. The residue fit's shared least squares is
checked against separate single-entry fits, and the metric form of the least-squares rows
against the diagonal-weight form they generalise.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from simcat.app.results.hydro import read_hydrodb
from simcat.radiation import RadiationSpec, fit_radiation
from simcat.radiation.kernel import clean_damping
from simcat.radiation.metric import response_metric
from simcat.radiation.model import _stack
from simcat.radiation.vectfit import fit_residues

DATA = Path(__file__).resolve().parent / "data" / "radiation_barges.h5"
POLES = np.array([-0.3 + 0.0j, -0.05 + 0.6j, -0.1 + 1.1j])


def test_fit_residues_with_weights_differing_by_entry_factors_equals_separate_fits() -> None:
    rng = np.random.default_rng(4)
    s = 1j * np.linspace(0.1, 2.0, 30)
    resp = rng.normal(size=(30, 3)) + 1j * rng.normal(size=(30, 3))
    common = np.outer(rng.uniform(0.5, 2.0, 30), [1.0, 3.0, 0.1]) * (1 + 1j)
    shared = fit_residues(s, resp, common, POLES)
    for e in range(3):
        alone = fit_residues(s, resp[:, e:e + 1], common[:, e:e + 1], POLES)
        assert np.allclose(shared[:, e], alone[:, 0], rtol=1e-10, atol=1e-12)


def test_metric_rows_with_a_diagonal_metric_are_the_weighted_rows() -> None:
    rng = np.random.default_rng(5)
    design = rng.normal(size=(7, 4, 5)) + 1j * rng.normal(size=(7, 4, 5))
    w = rng.uniform(0.1, 2.0, size=(7, 4))
    diag = np.zeros((7, 4, 4), complex)
    diag[:, np.arange(4), np.arange(4)] = w
    assert np.array_equal(_stack(design, w * (1 + 1j)), _stack(design, diag))
    resp = design[..., 0]
    assert np.array_equal(_stack(resp, w * (1 + 1j)), _stack(resp, diag))


@pytest.fixture(scope="module")
def single_db():
    return read_hydrodb(DATA, group="single")


def _motions(db, added_mass, damping, system):
    m, b, c = (np.asarray(db.mass_matrix) + system[0], system[1],
               np.asarray(db.hydrostatic_stiffness) + system[2])
    w = db.omega[:, None, None]
    z = -w**2 * (m + added_mass) - 1j * w * (b + damping) + c
    force = np.eye(db.n_dof)[:, None, :]      # the fixture has no excitation: unit forces
    return np.einsum("wij,hj->whi", np.linalg.inv(z), force[:, 0])   # (nw, n forces, n)


def test_response_metric_predicts_the_motion_change(single_db) -> None:
    """dx = i omega H conj(dK) x: the metric's rows against motions (and the moorings' loads)
    re-solved with B + Re dK and A + Im dK / omega, for a perturbation of 1e-5 of the kernel
    (linear: agreement to ~1e-5 relative, asserted 1e-3)."""
    db = single_db
    n = db.n_dof
    am = 0.5 * (db.added_mass + np.swapaxes(db.added_mass, 1, 2))
    bd = clean_damping(db.radiation_damping)[0]
    # a mooring-like spring and damper in the horizontal DOFs, as a case's connectors add
    system = (np.zeros((n, n)), np.diag([2e5, 2e5, 0, 1e8, 0, 1e8]),
              np.diag([4e4, 4e4, 0, 0, 0, 2e7]))
    metric = response_metric(db.omega, db, am, bd, system)
    iu, ju = np.triu_indices(n)
    rng = np.random.default_rng(6)
    k = bd + 1j * db.omega[:, None, None] * (am - am[-1])
    scale = 1e-5 * np.abs(k).max(axis=0)
    dk = (rng.normal(size=k.shape) + 1j * rng.normal(size=k.shape)) * scale
    dk = 0.5 * (dk + np.swapaxes(dk, 1, 2))
    x0 = _motions(db, am, bd, system)
    x1 = _motions(db, am + dk.imag / db.omega[:, None, None], bd + dk.real, system)
    pred = np.einsum("sre,se->sr", metric, dk[:, iu, ju]).reshape(*x0.shape[:2], 2 * n)
    # the system's loads on the bodies, y = (-w^2 M_s - i w B_s + K_s) x, are the other outputs
    zs = -db.omega[:, None, None] ** 2 * system[0] - 1j * db.omega[:, None, None] * system[1] \
        + system[2]
    y0, y1 = (np.einsum("wij,whj->whi", zs, x) for x in (x0, x1))
    for out0, out1, p in ((x0, x1, pred[..., :n]), (y0, y1, pred[..., n:])):
        big = np.abs(out0) >= 0.05 * np.abs(out0).max(axis=2, keepdims=True)   # where s = |x|
        rel = (out1 - out0) / np.abs(out0).clip(1e-300)
        err = np.abs(p.conj() - rel)[big]
        assert err.max() < 1e-3 * np.abs(rel[big]).max()
        assert np.abs(rel[big]).max() > 1e-7       # the perturbation did move them


def test_response_weighting_lowers_the_motion_error(single_db) -> None:
    """Same poles and bases (the order and reduction follow the per-entry error in both), the
    cores refitted and the passivity repaired for the motions: the motion error must drop."""
    db = single_db
    peak = fit_radiation(db, RadiationSpec())
    resp = fit_radiation(db, dataclasses.replace(RadiationSpec(), weighting="response"))
    for fit in (peak, resp):
        assert np.all(np.linalg.eigvals(fit.A).real < 0)
        assert fit.report.passivity_margin >= 0
    assert resp.report.weighting == "response"
    assert resp.report.motion_error < 0.8 * peak.report.motion_error, (
        peak.report.summary(), resp.report.summary())


def test_fast_path_gives_the_former_methods_fit(single_db, monkeypatch) -> None:
    """The fast path (idle cuts of the passivity repair dropped, the response metric's rows
    compressed to their triangular factor, the reduction's trials fitted to the motions
    directly) against the former method on the same data, response weighting with a mooring:
    the same reduction (states), and the same fit to the repair's tolerance."""
    import simcat.radiation.fit as fit_module

    db = single_db
    n = db.n_dof
    system = (np.zeros((n, n)), np.diag([2e5, 2e5, 0, 1e8, 0, 1e8]),
              np.diag([4e4, 4e4, 0, 0, 0, 2e7]))
    spec = dataclasses.replace(RadiationSpec(), weighting="response", motion_accuracy=0.02)
    fast = fit_radiation(db, spec, system=system)
    monkeypatch.setattr(fit_module, "METHOD", fit_module.FORMER_METHOD)
    former = fit_radiation(db, spec, system=system)
    assert fast.n_states == former.n_states
    for fit in (fast, former):
        assert fit.report.passivity_margin >= 0 and np.all(np.linalg.eigvals(fit.A).real < 0)
    s = 1j * db.omega
    k_fast, k_former = fast.kernel.frequency_response(s), former.kernel.frequency_response(s)
    d = np.sqrt(np.diagonal(np.abs(k_former).max(axis=0)))
    # the two repairs stop at the same margin by different iterations: their fits differ far
    # below the fit's own error (per entry ~1 %), in the DOF scaling of the fit's measure
    assert (np.abs(k_fast - k_former).max(axis=0) / np.outer(d, d)).max() < 1e-4
    assert abs(fast.report.motion_error - former.report.motion_error) <= 1e-3 * former.report.motion_error

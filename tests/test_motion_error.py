"""The reported motion error of a peak-weighted radiation fit
(:meth:`simcat.radiation.fitband.FitTargets.motion_error` with ``response_metric(...,
load_floor=True)``) on a free floater: no restoring in surge, sway and yaw, and a system that is a roll damper only
(as a case's ``extra_damping``), whose load vanishes where the roll does (unit surge force on a
symmetric barge). Each relative error is measured against the motion (load) itself or its floor
(:func:`simcat.radiation.metric.response_metric`); the figure must be 0 for an exact kernel, the
linear propagation of a known damping error, and of the size of the kernel's relative error.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from simcat.app.results.hydro import read_hydrodb
from simcat.radiation import RadiationSpec
from simcat.radiation.fit import FitMethod
from simcat.radiation.fitband import fit_targets, prepare_band
from simcat.radiation.metric import response_metric

DATA = Path(__file__).resolve().parent / "data" / "radiation_barges.h5"
ROLL_DAMPING = 1e8          # [N m s/rad], of the order of 5 % of the barge's critical roll damping


class _Kernel:
    """K(i omega) given on the band (the BEM's, plus ``dk``): stands in for a fitted model."""

    def __init__(self, s: np.ndarray, k: np.ndarray) -> None:
        self.s, self.k = s, k

    def frequency_response(self, s: np.ndarray) -> np.ndarray:
        assert np.array_equal(s, self.s)
        return self.k


@pytest.fixture(scope="module")
def setup():
    db = read_hydrodb(DATA, group="single")
    assert not np.any(np.diagonal(db.hydrostatic_stiffness)[[0, 1, 5]])   # free in the plane
    n = db.n_dof
    system = (np.zeros((n, n)), np.diag([0.0, 0, 0, ROLL_DAMPING, 0, 0]), np.zeros((n, n)))
    spec = RadiationSpec()
    band = prepare_band(db, spec, [])
    tg = fit_targets(db, spec, band, system, FitMethod())
    tg = replace(tg, metric=response_metric(band.omega, db, band.am, band.bd, system, load_floor=True))
    w = band.omega[:, None, None]
    k = band.bd + 1j * w * (band.am - band.a_inf[None])
    return db, system, band, tg, k


def _motions(db, band, damping, system) -> np.ndarray:
    """Motions (nw, n forces, n) under a unit force in each DOF (the fixture has no excitation)."""
    w = band.omega[:, None, None]
    z = (-w**2 * (np.asarray(db.mass_matrix) + band.am) - 1j * w * (system[1] + damping)
         + np.asarray(db.hydrostatic_stiffness))
    return np.linalg.inv(z).transpose(0, 2, 1)      # x_h = H e_h: the columns of H


def test_exact_kernel_gives_zero(setup) -> None:
    db, system, band, tg, k = setup
    model = _Kernel(tg.s, k)
    assert tg.motion_error(model) == 0.0
    assert tg.motion_error(model, worst=True) == 0.0


def test_damping_error_gives_its_linear_propagation(setup) -> None:
    """dB in surge/surge, 1e-6 of its peak: the figure is the largest RMS over the band of
    |x(B + dB) - x(B)| / s (s = max(|x|, 5 % of the largest motion of its kind), re-solved),
    to 1e-3 relative (second order ~1e-6). The roll damper's load rows equal the roll rows
    (its load is omega B x_roll), so the motions alone give the figure."""
    db, system, band, tg, k = setup
    delta = 1e-6 * np.abs(k[:, 0, 0]).max()
    dk = np.zeros_like(k)
    dk[:, 0, 0] = delta
    figure = tg.motion_error(_Kernel(tg.s, k + dk))
    x0 = _motions(db, band, band.bd, system)
    x1 = _motions(db, band, band.bd + dk.real, system)
    rot = np.array([nm.endswith(("roll", "pitch", "yaw")) for nm in db.dof_names])
    kind = np.where(rot, max(10.0, *(np.linalg.norm(b.reference_point) for b in db.bodies)), 1.0)
    size = np.abs(x0) * kind
    s = np.maximum(size, 0.05 * size.max(axis=2, keepdims=True)) / kind
    expected = np.sqrt(np.mean((np.abs(x1 - x0) / s) ** 2, axis=0)).max()
    assert expected > 1e-8                  # the error did move the motions
    assert figure == pytest.approx(expected, rel=1e-3)


def test_free_floater_with_a_roll_damper_gives_the_kernels_error_size(setup) -> None:
    """A random error of 1e-3 of each entry's peak: the roll damper's load rows equal the
    roll motion rows (1e-9 relative), though the load vanishes with the roll under a unit surge
    force (the former metric measured it against itself: ~1e9 x the kernel's error); the
    figure lies within a factor of 10 of the kernel's relative error (4.4 x measured)."""
    db, system, band, tg, k = setup
    n = db.n_dof
    rng = np.random.default_rng(1)
    eps = 1e-3
    dk = (rng.normal(size=k.shape) + 1j * rng.normal(size=k.shape)) * eps * np.abs(k).max(axis=0)
    dk = 0.5 * (dk + np.swapaxes(dk, 1, 2))
    rows = np.einsum("sre,se->sr", tg.metric, dk[:, tg.iu, tg.ju]).reshape(len(band.omega), n, 2 * n)
    roll = db.dof_names.index("barge1.roll")
    np.testing.assert_allclose(np.abs(rows[..., n + roll]), np.abs(rows[..., roll]), rtol=1e-9)
    others = [i for i in range(n) if i != roll]
    assert np.all(rows[..., n:][..., others] == 0)      # no system load in the other DOFs
    figure = tg.motion_error(_Kernel(tg.s, k + dk))
    assert np.isfinite(figure)
    assert 0.1 * eps < figure < 10 * eps


def test_the_response_fit_keeps_the_loads_own_floor(setup) -> None:
    """The response-weighted fit's metric (its objective and target) is the default floor, not
    the report's load floor, which differs here (the roll damper's load in the surge rows)."""
    db, system, band, _, _ = setup
    spec = replace(RadiationSpec(), weighting="response")
    tg = fit_targets(db, spec, band, system, FitMethod())
    default = response_metric(band.omega, db, band.am, band.bd, system)
    floored = response_metric(band.omega, db, band.am, band.bd, system, load_floor=True)
    assert np.array_equal(tg.metric, default)
    assert not np.allclose(default, floored)

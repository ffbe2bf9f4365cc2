"""BEM error bands on the frequency-domain figures (simcat.freqdomain.figures, issue 28 item 3):
each RAO and coefficient curve shaded by +- its stored error estimate, in the curve's units."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import PolyCollection

from simcat.freqdomain import figures


@pytest.fixture
def drawn(monkeypatch):
    """The figures drawn (not saved): a list of (Figure, path)."""
    out: list = []

    def keep(fig, path):
        out.append((fig, Path(path)))
        return Path(path)

    monkeypatch.setattr(figures, "_save", keep)
    return out


def _band_limits(ax) -> tuple[np.ndarray, np.ndarray]:
    """The (x, y) vertices of the axes' one shaded band."""
    (band,) = [c for c in ax.collections if isinstance(c, PolyCollection)]
    v = band.get_paths()[0].vertices
    return v[:, 0], v[:, 1]


def _assert_band(ax, x_points: np.ndarray, curve: np.ndarray, error: np.ndarray) -> None:
    """The band at each x spans curve -+ |error|."""
    x, y = _band_limits(ax)
    for xi, lo, hi in zip(x_points, curve - np.abs(error), curve + np.abs(error), strict=True):
        at = np.isclose(x, xi)
        assert np.isclose(y[at].min(), lo) and np.isclose(y[at].max(), hi), (xi, y[at], lo, hi)


def test_rao_band_is_the_motion_error_in_the_figure_units(drawn, tmp_path):
    omega = np.array([0.5, 1.0, 1.5])
    rng = np.random.default_rng(1)
    motion = rng.normal(size=(3, 6)) + 1j * rng.normal(size=(3, 6))
    error = 0.1 * (rng.normal(size=(3, 6)) + 1j * rng.normal(size=(3, 6)))
    figures.plot_raos({"twin": (omega, motion)}, "t", tmp_path / "r.png", bands={"twin": error})
    (fig, _), = drawn
    axes = fig.axes
    for k in (1, 4):                                   # sway [m/m], pitch [deg/m]
        unit = np.rad2deg(1.0) if k >= 3 else 1.0
        _assert_band(axes[k], 2 * np.pi / omega, np.abs(motion[:, k]) * unit, np.abs(error[:, k]) * unit)
    # no band for a curve without an error
    figures.plot_raos({"twin": (omega, motion)}, "t", tmp_path / "r.png")
    assert not [c for c in drawn[1][0].axes[0].collections if isinstance(c, PolyCollection)]


def test_pipeline_figures_draw_the_stored_errors(drawn, tmp_path):
    """With error_estimate = true the stage's figures read hydro/*_error and rao/motion_error
    and shade them; the figures' key changes with them."""
    from test_bem_error import _raw

    from simcat.app import freqstage
    from simcat.app.loader import case_from_dict
    from simcat.app.pipeline import Pipeline

    p = Pipeline(case_from_dict(_raw(error_estimate=True), path=tmp_path / "case.toml"), tmp_path / "results.h5")
    run = p.raos()
    errors, keys = freqstage.figure_errors(p, run)
    assert set(errors["main"]) == {"added_mass", "radiation_damping", "excitation_force", "motion"}
    assert errors["main"]["motion"].shape == run.raos["main"].motion.shape and keys["main"][0]
    freqstage.write_figures(p, run, None, tmp_path / "figures")
    by_name = {path.name: fig for fig, path in drawn}
    db = run.databases["main"]
    _assert_band(by_name["added_mass_c.png"].axes[2], db.omega, db.added_mass[:, 2, 2],   # heave-heave
                 errors["main"]["added_mass"][:, 2, 2])
    _assert_band(by_name["excitation_c_0deg.png"].axes[0], 2 * np.pi / db.omega,          # surge force
                 np.abs(db.excitation_force[0, :, 0]), errors["main"]["excitation_force"][0, :, 0])
    _assert_band(by_name["rao_c_0deg.png"].axes[2], 2 * np.pi / db.omega,                 # heave RAO
                 np.abs(run.raos["main"].motion[0, :, 2]), errors["main"]["motion"][0, :, 2])
    plain = Pipeline(case_from_dict(_raw(), path=tmp_path / "plain.toml"), tmp_path / "plain.h5")
    plain_run = plain.raos()
    assert freqstage.figure_errors(plain, plain_run) == ({}, {})

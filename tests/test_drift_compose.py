"""The mean drift composes with the gap lid and the wave probes (issue 26, item 3;
simcat.hydro.drift_direct): the lid / probe path keeps the source strengths the drift needs.

The case is the composition table's base (tests/composition_fixtures.py: two 20 x 8 x 2 m boxes
side by side, 6 m gap, a spring tie, 4 m panels, 8 frequencies, beam and head seas), symmetric
about y = 0 and x = 0; each variant of it is solved once (about 5 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from composition_fixtures import pair_raw

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline

EPS = 0.1
"""The dissipative lid's eps [-] (near the upper end of what calibrates gap resonances)."""

_ROUND = 1e-9
"""Two linear solvers of the same matrices (Capytaine's and the lid path's), relative to the
largest value: round-off (1e-13 measured)."""


def _raw(eps: float | None = None, probes: bool = False) -> dict:
    raw = pair_raw("mean_drift", "probes") if probes else pair_raw("mean_drift")
    if eps is not None:
        raw["mesh"]["gap_lid"] = {"epsilon": eps}
    return raw


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """(eps, probes) -> (RAO result of the main configuration, database, results file)."""
    root = tmp_path_factory.mktemp("drift_compose")
    out: dict = {}

    def get(eps: float | None = None, probes: bool = False):
        key = (eps, probes)
        if key not in out:
            folder = root / f"eps{eps}_probes{probes}"
            folder.mkdir()
            p = Pipeline(case_from_dict(_raw(eps, probes), path=folder / "pair.toml"), folder / "results.h5")
            out[key] = (p.raos().raos["main"], p.database(), folder / "results.h5")
        return out[key][:2]
    get.files = out   # type: ignore[attr-defined]
    return get


_METHODS = ("mean_drift_pressure", "mean_drift_control_surface", "mean_drift_far_field")


def _same(a, b, rtol: float, what: str) -> None:
    x, y = np.asarray(a), np.asarray(b)
    assert np.array_equal(np.isnan(x), np.isnan(y)), what
    assert np.nanmax(np.abs(x - y)) <= rtol * np.nanmax(np.abs(x)), what


def test_a_lid_of_eps_zero_leaves_every_drift_as_without_it(solved) -> None:
    """At eps = 0 the lid's rows read sigma_L = 0: every method's drift is the case's without a
    lid (Capytaine's own solve), to round-off."""
    base, _ = solved()
    lid0, db = solved(0.0)
    assert db.gap_lid_epsilon == 0.0
    for q in _METHODS:
        _same(getattr(base, q), getattr(lid0, q), _ROUND, q)
    assert np.abs(base.mean_drift_far_field).max() > 0


def test_wave_probes_do_not_change_the_drift(solved) -> None:
    """Probes only sample the elevation: with a dissipative lid the drift with probes is the
    drift without them bit for bit (the same solve); probes alone send the case to the lid path,
    whose drift is Capytaine's path's to round-off."""
    with_lid, db = solved(EPS, probes=True)
    assert db.probe_names == ("p1",) and db.diffraction_elevation is not None
    without, _ = solved(EPS)
    for q in _METHODS + ("mean_drift", "mean_drift_spread"):
        a, b = getattr(with_lid, q), getattr(without, q)
        assert np.array_equal(a, b, equal_nan=True), q
    alone, _ = solved(None, probes=True)
    base, _ = solved()
    for q in _METHODS:
        _same(getattr(base, q), getattr(alone, q), _ROUND, q)


def test_the_drift_with_a_lid_is_mirror_symmetric(solved) -> None:
    """The boxes and the lid are symmetric about y = 0 and x = 0. Head seas (180 deg): box a's
    surge equals box b's, its sway and yaw are b's mirrored; beam seas (90 deg): no surge or yaw
    on either box. Per method; to 1e-6 of the largest drift (symmetric meshes; the lid's sources
    and the waterline points both lie on z = 0, where the free-surface Green function is
    tabulated: 1e-7 measured, 1e-10 without the lid)."""
    r, _ = solved(EPS)
    heading = list(np.round(np.rad2deg(solved(EPS)[1].heading)))
    head, beam = heading.index(180.0), heading.index(90.0)
    for q in ("mean_drift_pressure", "mean_drift_control_surface", "mean_drift"):
        d = getattr(r, q)
        tol = 1e-6 * np.nanmax(np.abs(d))
        np.testing.assert_allclose(d[head, :, 0], d[head, :, 6], rtol=0, atol=tol, err_msg=q)
        np.testing.assert_allclose(d[head, :, 1], -d[head, :, 7], rtol=0, atol=tol, err_msg=q)
        np.testing.assert_allclose(d[head, :, 5], -d[head, :, 11], rtol=0, atol=tol, err_msg=q)
        assert np.abs(d[beam][:, [0, 5, 6, 11]]).max() <= tol, q
        assert np.abs(d[head, :, 1]).max() > 100 * tol, q        # the mirrored sway is not zero


def _lid_force(r, db) -> np.ndarray:
    x = np.concatenate([np.ones(r.motion.shape[:2] + (1,)), r.motion], axis=2)
    return np.einsum("bwa,bwiac,bwc->bwi", x.conj(), db.drift.lid_force, x).real


def test_the_lid_force_in_long_waves_is_the_momentum_of_the_power_it_absorbs(solved) -> None:
    """In long waves the boxes barely disturb the wave, and the lid (surface pressure
    p_s = eps rho omega phi) absorbs the incident wave's power P = eps rho g omega / 2 per unit
    area and amplitude squared (deep water); the momentum it takes is P / c, c = g / omega, so
    its force on the fluid is eps rho omega^2 / 2 times its area, against the waves' direction.
    At omega = 0.3 rad/s (kL = 0.18 over the boxes' length): within 1 %. The hulls themselves
    barely feel such waves, so the far field with L added (the hulls' total) is small beside L
    (under 10 %, 4 % measured), while the momentum flux at infinity alone is the lid's share
    and the hulls' together (L taken the wrong way round would double it)."""
    r, db = solved(EPS)
    k = int(np.argmin(db.omega))
    assert db.omega[k] == pytest.approx(0.3)
    heading = list(np.round(np.rad2deg(db.heading)))
    area = 20.0 * 6.0                                         # the gap between the boxes
    rho = db.rho
    expected = 0.5 * EPS * rho * db.omega[k] ** 2 * area
    L = _lid_force(r, db)
    assert L[heading.index(180.0), k, 0] == pytest.approx(expected, rel=0.01)    # waves to -x: +x
    assert L[heading.index(90.0), k, 1] == pytest.approx(-expected, rel=0.01)    # waves to +y: -y
    far = r.mean_drift_far_field
    head, beam = heading.index(180.0), heading.index(90.0)
    assert abs(far[head, k, 0]) < 0.1 * expected and abs(far[beam, k, 1]) < 0.1 * expected


def _global(d: np.ndarray, refs: np.ndarray) -> np.ndarray:
    """Per-body drift summed: surge, sway and the yaw moment about the global z axis."""
    out = np.zeros(d.shape[:2] + (3,))
    for b, (x, y, _) in enumerate(refs):
        fx, fy, mz = d[..., 6 * b], d[..., 6 * b + 1], d[..., 6 * b + 5]
        out[..., 0] += fx
        out[..., 1] += fy
        out[..., 2] += mz + x * fy - y * fx
    return out


def test_control_surfaces_and_far_field_balance_with_a_dissipative_lid(solved) -> None:
    """With eps > 0 the far field (momentum flux at infinity) is the force on the hulls and the
    lid; simcat adds the lid's force L, so the stored far field is the hulls' total, which the
    sum of the two boxes' control surfaces (each with L over the lid panels its box holds) must
    equal. Within 3 % of each heading's largest far-field force (the control surface and the far
    field agree within 1-2.3 % on the twin barges without a lid, docs/drift.md); without L the
    far field misses at both headings (by 4 % of that force in beam seas, 36 % in head seas)."""
    r, db = solved(EPS)
    refs = np.array([b.reference_point for b in db.bodies])
    cs = _global(r.mean_drift_control_surface, refs)
    far = r.mean_drift_far_field
    L = _lid_force(r, db)
    for m in range(len(db.heading)):
        top = np.abs(far[m, :, :2]).max()
        assert np.abs(cs[m, :, :2] - far[m, :, :2]).max() <= 0.03 * top
        assert np.abs(cs[m, :, :2] - (far[m, :, :2] - L[m, :, :2])).max() > 0.03 * top


def test_a_dissipative_lid_leaves_the_vertical_drift_to_the_pressure_integration(solved) -> None:
    """With eps > 0 in a box the control surface's heave, roll and pitch are NaN (the lid's mean
    second-order pressure is not defined): rao/mean_drift takes the pressure integration there,
    the control surface in surge, sway and yaw; at eps = 0 the control surface gives all six."""
    r, _ = solved(EPS)
    cs = r.mean_drift_control_surface
    vertical = [2, 3, 4, 8, 9, 10]
    assert np.isnan(cs[..., vertical]).all() and np.isfinite(cs[..., [0, 1, 5, 6, 7, 11]]).all()
    assert [r.mean_drift_method[j] for j in vertical] == ["pressure_integration"] * 6
    np.testing.assert_array_equal(r.mean_drift[..., vertical], r.mean_drift_pressure[..., vertical])
    lid0, _ = solved(0.0)
    assert np.isfinite(lid0.mean_drift_control_surface).all()
    assert set(lid0.mean_drift_method) == {"control_surface"}


def test_the_lid_drift_is_stored_and_read_back(solved, tmp_path: Path) -> None:
    """The lid's force goes into the results file with the drift operator: a fresh pipeline on
    the same file reuses the database and gives the same far field."""
    import shutil

    from conftest import refusing_solvers

    r, _ = solved(EPS)
    shutil.copy(solved.files[(EPS, False)][2], tmp_path / "results.h5")
    p = Pipeline(case_from_dict(_raw(EPS), path=tmp_path / "pair.toml"), tmp_path / "results.h5",
                 solvers=refusing_solvers("the BEM ran again: the stored database was not reused"))
    again = p.raos().raos["main"]
    np.testing.assert_array_equal(again.mean_drift_far_field, r.mean_drift_far_field)


def _regular(model: str) -> dict:
    return {"name": "reg", "waves": "regular", "height": 3.0, "period": float(2 * np.pi / 1.1),
            "heading": 90.0, "duration": 300.0, "dt": 0.1, "ramp": 60.0, "drift_force": model}


@pytest.mark.parametrize("model", ["newman", "qtf"])
@pytest.mark.parametrize("feature", ["gap_lid", "probes", "grading"])
def test_the_slow_drift_in_a_regular_wave_is_the_lid_or_probe_cases_drift(feature, model, tmp_path) -> None:
    """The time domain's drift force with a gap lid (eps = 0.1), probes or a graded mesh
    (``grading = "cosine"``): in a regular wave of
    amplitude A (1.5 m, omega = 1.1 rad/s on the grid, beam seas) its mean is A^2 times the
    drift at that frequency, rao/mean_drift for Newman's and for "qtf" (the own QTF's diagonal
    is made rao/mean_drift, docs/drift.md); to 1e-6 of the largest (a regular wave has
    one component: no interpolation between frequencies)."""
    import h5py

    raw = pair_raw("qtf_own" if model == "qtf" else "newman")
    if feature == "gap_lid":
        raw["mesh"]["gap_lid"] = {"epsilon": EPS}
    elif feature == "grading":
        raw["mesh"]["grading"] = "cosine"
    else:
        raw["wave_probes"] = [{"name": "p1", "position": [0.0, 0.0]}]
    raw["simulations"] = [_regular(model)]
    p = Pipeline(case_from_dict(raw, path=tmp_path / "pair.toml"), tmp_path / "results.h5")
    r, db = p.raos().raos["main"], p.database()
    p.simulate()
    with h5py.File(tmp_path / "results.h5", "r") as f:
        force = f["simulations/reg/mean_drift_force"][()]
    k = int(np.argmin(np.abs(db.omega - 1.1)))
    m = list(np.round(np.rad2deg(db.heading))).index(90.0)
    assert db.omega[k] == pytest.approx(1.1)
    drift = r.mean_drift[m, k]        # the own QTF's diagonal is the model's mean drift too
    np.testing.assert_allclose(force, 1.5**2 * drift, rtol=0, atol=1e-6 * np.abs(drift).max())
    assert np.abs(drift[[1, 7]]).min() > 1e-3 * np.abs(drift).max()      # the sway drift of both boxes

"""Gap-resonance predictions and the identification of peaks of the damping."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import dblquad

from simcat.conventions import wavenumber
from simcat.freqdomain.gap import (
    GapGeometry,
    calibrate_epsilon,
    damping_peaks,
    gap_resonance_table,
    molin_frequencies,
    molin_j,
    sloshing_deep_water,
    sloshing_finite_depth,
    table_markdown,
)
from simcat.hydro.database import BodyInfo, HydroDB


def _geometry(**kw):
    base = dict(gap_width=41.0, draft=4.0, overall_breadth=95.86, length=91.44, water_depth=347.8, g=9.81)
    base.update(kw)
    return GapGeometry(**base)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_molin_j_is_its_defining_double_integral(n):
    # J_n = -(lambda_n / pi) <psi, ln|x - x'| psi> / <psi, psi>, psi = cos(n pi x / b), here b = 1.
    def f(y, x):
        return np.cos(n * np.pi * x) * np.cos(n * np.pi * y) * np.log(abs(x - y))

    lower, _ = dblquad(f, 0, 1, 0, lambda x: x, epsabs=1e-11)      # symmetric: twice the lower half
    direct = -(n * np.pi / np.pi) * 2 * lower / 0.5
    assert molin_j(n) == pytest.approx(direct, rel=1e-6)


def test_molin_piston_double_integral_and_formula():
    # The piston mode's added length b f: int int ln|x - x'| over (0, b)^2 = b^2 (ln b - 3/2).
    b = 3.0
    # inner integral int_0^x ln(x - y) dy = x ln x - x in closed form, the outer one by quadrature
    from scipy.integrate import quad

    value, _ = quad(lambda x: x * np.log(x) - x if x > 0 else 0.0, 0, b, epsabs=1e-12)
    assert 2 * value == pytest.approx(b**2 * (np.log(b) - 1.5), rel=1e-9)
    g = _geometry()
    f = (1.5 + np.log(g.overall_breadth / (2 * g.gap_width))) / np.pi
    assert molin_frequencies(g, 1)[0] == pytest.approx(np.sqrt(9.81 / (4.0 + 41.0 * f)), rel=1e-12)


def test_molin_tends_to_the_deep_tank_as_the_draft_grows():
    # A very deep gap column is a deep tank: omega_n^2 = g n pi / b, the seed's Eq. 20.
    deep = _geometry(draft=1e4)
    np.testing.assert_allclose(molin_frequencies(deep, 5)[1:], sloshing_deep_water(deep, 5), rtol=1e-9)
    # With J_n < 1, omega_n^2 / (g lambda_n) = (1 + J t) / (J + t) > 1 for t = tanh(lambda_n h) < 1:
    # a shallow gap column sloshes faster than a deep tank, approaching it as the draft grows.
    drafts = [2.0, 4.0, 8.0, 16.0, 64.0]
    first = [molin_frequencies(_geometry(draft=h), 1)[1] for h in drafts]
    assert np.all(np.diff(first) < 0) and first[-1] > sloshing_deep_water(_geometry(), 1)[0]
    # The piston mode, by contrast, drops with the draft (a longer column to lift).
    piston = [molin_frequencies(_geometry(draft=h), 1)[0] for h in drafts]
    assert np.all(np.diff(piston) < 0)
    # J_n -> 1 for short modes (their flow below the keels is a deep-water wave).
    assert molin_j(40) == pytest.approx(1.0, abs=0.01)


def test_finite_depth_matters_only_in_shallow_water():
    g = _geometry()
    # k_1 H = pi 347.8 / 41 = 27: tanh = 1 - 4e-24, the two formulas agree to round-off.
    np.testing.assert_allclose(sloshing_finite_depth(g, 7), sloshing_deep_water(g, 7), rtol=1e-14)
    shallow = _geometry(water_depth=5.0)
    k = np.pi / 41.0
    assert sloshing_finite_depth(shallow, 1)[0] == pytest.approx(np.sqrt(9.81 * k * np.tanh(5 * k)), rel=1e-12)


def _synthetic_db(peaks_at, omega):
    n = 6
    b = np.zeros((len(omega), n, n))
    for w0 in peaks_at:
        b[:, 5, 5] += 1e8 / (1 + ((omega - w0) / 0.01) ** 2)
        b[:, 1, 1] += 3e6 / (1 + ((omega - w0) / 0.015) ** 2)
    b[:, 5, 5] += 1e6 * omega            # a smooth background
    body = BodyInfo(name="barge1", reference_point=np.zeros(3), center_of_gravity=np.zeros(3),
                    center_of_buoyancy=np.zeros(3), volume=1.0, mass=1.0)
    return HydroDB(dof_names=tuple(f"barge1.{d}" for d in ("surge", "sway", "heave", "roll", "pitch", "yaw")),
                   bodies=(body,), omega=omega, heading=np.array([0.0]), added_mass=np.zeros_like(b),
                   radiation_damping=b, excitation_force=np.zeros((1, len(omega), n), complex),
                   hydrostatic_stiffness=np.zeros((n, n)), mass_matrix=np.eye(n))


def test_damping_peaks_are_found_between_grid_points():
    omega = np.arange(0.5, 1.6, 0.005)
    true = [0.8123, 1.2057]
    found = damping_peaks(_synthetic_db(true, omega), "barge1")
    np.testing.assert_allclose(found["yaw-yaw"], true, atol=0.1 * 0.005)   # parabola: well below a step
    np.testing.assert_allclose(found["sway-sway"], true, atol=0.1 * 0.005)
    assert found["sway-heave"].size == 0


def test_table_identifies_modes_by_their_band_of_d_over_lambda():
    omega = np.arange(0.5, 1.6, 0.005)
    # Two modes placed at d/lambda = 0.47 and 0.98 (inside the bands of n = 1 and n = 2).
    d = 41.0
    true = [np.sqrt(9.81 * 2 * np.pi * r / d) for r in (0.47, 0.98)]
    table = gap_resonance_table(_synthetic_db(true, omega), _geometry(), "barge1", modes=3)
    ratio = d * wavenumber(table.identified[1:3], 347.8) / (2 * np.pi)
    np.testing.assert_allclose(ratio, [0.47, 0.98], atol=2e-3)
    assert np.isnan(table.identified[3])
    assert table.identified[0] == pytest.approx(true[0], abs=5e-4)     # the lowest peak
    text = table_markdown(table)
    assert "Molin" in text and "piston" in text and text.count("\n") == 1 + 4


GAP = (-50.0, 50.0, -10.0, 10.0)   # a lid rectangle (x0, x1, y0, y1) [m] around the probe at the origin


def _probed_db(eps, zeta, omega):
    """A beam-sea database with one probe at the gap's centre whose incident + diffracted
    elevation is a single resonance of damping ratio ``zeta`` at 1 rad/s, lid eps ``eps``."""
    eta = 0.02 / (1.0 - omega**2 - 2j * zeta * omega)
    return _synthetic_db([], omega).replace(
        heading=np.array([np.pi / 2]), excitation_force=np.zeros((1, len(omega), 6), complex),
        gap_lid_epsilon=eps, probe_names=("gap",), probe_positions=np.zeros((1, 3)),
        radiation_elevation=np.zeros((len(omega), 6, 1), complex), diffraction_elevation=eta[None, :, None])


def test_calibrate_epsilon_inverts_a_damping_linear_in_eps():
    # zeta = 0.01 + 0.2 eps exactly: the target 0.025 is reached at eps = 0.075; the fitted
    # resonance model is the data's own form, so the fit recovers zeta to round-off (rel 1e-4)
    omega = np.linspace(0.5, 1.5, 201)
    dbs = [_probed_db(e, 0.01 + 0.2 * e, omega) for e in (0.2, 0.0, 0.1)]   # any order
    cal = calibrate_epsilon(dbs, GAP, 0.025)
    assert cal.epsilons == (0.0, 0.1, 0.2)
    assert cal.zetas == pytest.approx([0.01, 0.03, 0.05], rel=1e-4)
    assert cal.epsilon == pytest.approx(0.075, rel=1e-4)


def test_calibrate_epsilon_refuses_a_database_without_probes_or_lid():
    omega = np.linspace(0.5, 1.5, 201)
    bare = _probed_db(0.1, 0.03, omega).replace(probe_names=(), probe_positions=None,
                                                radiation_elevation=None, diffraction_elevation=None)
    with pytest.raises(ValueError, match=r"^the calibration databases have no wave probes$"):
        calibrate_epsilon([_probed_db(0.0, 0.01, omega), bare], GAP, 0.02)
    unlidded = _probed_db(None, 0.01, omega)
    with pytest.raises(ValueError, match=r"^a calibration database has no gap lid"):
        calibrate_epsilon([_probed_db(0.1, 0.03, omega), unlidded], GAP, 0.02)

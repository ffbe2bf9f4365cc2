"""``gap_lid = {damping_ratio, mode}``: the calibration lands on the named gap mode.

A synthetic gap shaped like the shipped twin barges' (91.44 m long, d = 41 m wide, deep water)
whose elevation at 11 probes along the centreline is a sum of three single-mode resonances of
known frequency and damping ratio zeta(eps) = zeta_0 + s eps: the piston mode (0.63 rad/s,
d/lambda = 0.27, inside sloshing 1's band, small and broad), sloshing 1 (0.973 rad/s) and
sloshing 2 (1.267 rad/s, the largest peak, as on the shipped barges). The eps for a target is
then (target - zeta_0) / s exactly; the fit (:func:`mode_damping`) sees the other modes' tails
as its linear background, which it does not follow exactly.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from simcat.freqdomain.gap import calibrate_epsilon
from simcat.freqdomain.gaplid_calibration import GapModeError, across_heading, find_gap_mode, mode_band

GAP = (-45.72, 45.72, -20.5, 20.5)
L = GAP[1] - GAP[0]
# mode: (omega_n [rad/s], zeta_0, slope s, peak |eta| at eps = 0, shape along the gap)
MODES = {
    "piston": (0.63, 0.10, 0.50, 1.5, lambda x: np.ones_like(x)),
    "sloshing 1": (0.973, 0.02, 0.40, 3.0, lambda x: np.cos(np.pi * x / L) + 0.2),
    "sloshing 2": (1.267, 0.003, 0.55, 8.0, lambda x: np.cos(2 * np.pi * x / L)),
}
EPS = (0.0, 0.02, 0.05)
X = GAP[0] + L * (np.arange(11) + 0.5) / 11


def _db(eps: float, omega: np.ndarray) -> SimpleNamespace:
    """The calibration sweep's database at ``eps``: what calibrate_epsilon reads of a HydroDB."""
    eta = np.zeros((2, len(omega), len(X)), dtype=complex)
    for kb, weight in enumerate((1.0, 0.4)):          # beam sea, and a heading exciting less
        for wn, z0, s, peak, shape in MODES.values():
            z = z0 + s * eps
            h = peak * (2j * z0 * wn**2) / (wn**2 - omega**2 - 2j * z * wn * omega)
            eta[kb] += weight * h[:, None] * shape(X)[None, :]
    return SimpleNamespace(gap_lid_epsilon=eps, omega=omega, heading=np.deg2rad([90.0, 150.0]),
                           diffraction_elevation=eta, probe_positions=np.c_[X, 0 * X, 0 * X],
                           probe_names=tuple(f"gap{i + 1}" for i in range(len(X))),
                           water_depth=np.inf, g=9.81)


FINE = np.round(np.arange(0.30, 1.60001, 0.01), 10)


@pytest.mark.parametrize(("mode", "target"), [("piston", 0.12), ("sloshing 1", 0.035), ("sloshing 2", 0.02)])
def test_calibration_lands_on_the_named_mode(mode, target):
    """Each eps of the sweep: the named mode's zeta within 5 % of zeta_0 + s eps and its frequency
    within 0.5 % (the fit's bias from the other modes' tails: measured up to 4 %, on sloshing 2
    at eps = 0.05); at the eps chosen the named mode's true damping ratio zeta_0 + s eps is the
    target within 5 % (measured 1.5 % on the piston); in beam sea (across the gap, not the
    150 deg heading). The rule it replaces (the largest elevation over the grid) lands on
    sloshing 2 whatever is named: for the piston's 0.12 it would give eps 0.21 and damp the
    piston to 0.205."""
    wn, z0, s, _, _ = MODES[mode]
    cal = calibrate_epsilon([_db(e, FINE) for e in EPS], GAP, target, mode=mode)
    assert cal.mode == mode and cal.epsilons == EPS
    np.testing.assert_allclose(cal.zetas, [z0 + s * e for e in EPS], rtol=0.05)
    np.testing.assert_allclose(cal.omega_n, wn, rtol=5e-3)
    assert z0 + s * cal.epsilon == pytest.approx(target, rel=0.05)
    assert cal.heading == pytest.approx(np.pi / 2)


def test_default_mode_is_the_piston():
    default = calibrate_epsilon([_db(e, FINE) for e in EPS], GAP, 0.12)
    assert default.mode == "piston" and default.omega_n[0] == pytest.approx(0.63, rel=5e-3)


def test_mode_bands_are_the_gap_resonance_tables():
    """Sloshing n lies where the gap's width is n/2 wavelengths +- 1/4 (deep water:
    omega^2 = g 2 pi (d/lambda) / d)."""
    lo, hi = mode_band(2, 41.0, np.inf, 9.81)
    assert lo == pytest.approx(np.sqrt(9.81 * 2 * np.pi * 0.75 / 41.0))
    assert hi == pytest.approx(np.sqrt(9.81 * 2 * np.pi * 1.25 / 41.0))
    assert lo < MODES["sloshing 2"][0] < hi


def test_a_mode_the_grid_does_not_reach_or_resolve_is_refused():
    """Sloshing 3 (1.37-1.62 rad/s for d = 41 m) has no peak on a grid ending at 1.30 rad/s; a
    0.05 rad/s grid has 3 within 15 % of the piston mode, 6 are needed; a
    mode_frequency outside the named sloshing mode's band is refused by its key."""
    short = FINE[FINE <= 1.3]
    with pytest.raises(GapModeError, match="sloshing 3 mode's band.*does not reach or resolve") as err:
        calibrate_epsilon([_db(e, short) for e in EPS], GAP, 0.05, mode="sloshing 3")
    assert err.value.key == "mode"
    coarse = np.round(np.arange(0.30, 1.60001, 0.05), 10)
    with pytest.raises(GapModeError, match="has 3 frequencies within 15% of the piston mode") as err:
        calibrate_epsilon([_db(e, coarse) for e in EPS], GAP, 0.14)
    assert err.value.key == "mode"
    db = _db(0.0, FINE)
    with pytest.raises(GapModeError, match="outside the sloshing 2 mode's band") as err:
        find_gap_mode(db.omega, db.heading, db.diffraction_elevation, db.probe_positions, GAP, 2, depth=np.inf,
                      g=9.81, near=0.973)
    assert err.value.key == "mode_frequency"


def test_modes_measured_across_the_gap():
    """The modes are measured in the heading most nearly across the gap (beam sea here, 90 deg
    for a gap along x; 0 deg for one along y): a sweep in head seas only is refused by name."""
    dbs = [_db(e, FINE) for e in EPS]
    for d in dbs:
        d.heading = np.deg2rad([180.0, 135.0])
    with pytest.raises(GapModeError, match="no heading within 30 deg of 90 deg") as err:
        calibrate_epsilon(dbs, GAP, 0.12)
    assert err.value.key == "damping_ratio"
    along_y = (GAP[2], GAP[3], GAP[0], GAP[1])
    assert across_heading(np.deg2rad([90.0, 10.0]), along_y) == 1
    assert across_heading(np.deg2rad([180.0, 90.0]), GAP) == 1


WIDE = """
name = "wide_gap"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 0.5
gap_lid = {lid}
[hydrodynamics]
omega = {{start = 1.8, stop = 4.6, num = 57}}
headings = [90.0]
infinite_frequency = false
[[bodies]]
name = "b1"
hull = {{type = "box", length = 4.0, beam = 1.0, draft = 1.0}}
position = [0.0, -1.5, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [0.35, 1.2, 1.2]
[[bodies]]
name = "b2"
hull = {{type = "box", length = 4.0, beam = 1.0, draft = 1.0}}
position = [0.0, 1.5, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [0.35, 1.2, 1.2]
[[wave_probes]]
name = "centre"
position = [0.0, 0.0]
[[wave_probes]]
name = "side"
position = [0.0, 0.75]
"""


def test_pipeline_calibrates_on_the_named_sloshing_mode(tmp_path):
    """BEM: two 4 x 1 x 1 m boxes with a 2 m gap (lid 4 x 2 m), beam sea. The piston is the
    lowest peak (2.5 rad/s); sloshing 1 (d/lambda = 0.55, 4.1 rad/s) is antisymmetric across
    the gap: a peak at the probe 0.75 m off the centreline, none at the centre (its node).
    ``mode = "sloshing 1"`` calibrates on it: the mode measured on the database solved at the
    chosen eps has the damping ratio asked for within 5 % (the line through the sweep, eps
    inside it; measured zeta = 0.0103, 0.0199, 0.0350 at eps 0, 0.02, 0.05, eps = 0.040, then
    0.0299), and the piston's calibration on the same sweep sits at its own frequency. The old
    rule (largest elevation at the gap's centre) could not see this mode at all."""
    import textwrap

    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline
    from simcat.freqdomain.gap import mode_damping
    from simcat.hydro.gaplid import configuration_lid

    path = tmp_path / "wide.toml"
    path.write_text(textwrap.dedent(WIDE.format(lid='{damping_ratio = 0.03, mode = "sloshing 1"}')))
    p = Pipeline(load_case(path), tmp_path / "results.h5")
    db = p.database()
    cal = p.calibrations["main"]
    lo, hi = mode_band(1, 2.0, np.inf, 9.81)
    assert cal.mode == "sloshing 1" and cal.probe == "side" and lo < cal.omega_n[0] < hi
    assert 0.0 < cal.epsilon < 0.05
    m = mode_damping(db.omega, db.diffraction_elevation[0, :, db.probe_names.index("side")], near=cal.omega_n[0])
    assert m.zeta == pytest.approx(0.03, rel=0.05)
    sweep = [p.database(n) for n in ("main_eps0", "main_eps0p02", "main_eps0p05")]
    eta0 = np.abs(sweep[0].diffraction_elevation[0])
    k = int(np.argmin(np.abs(sweep[0].omega - cal.omega_n[0])))
    assert eta0[k, 0] < 0.1 * eta0[k, 1]          # the centre is the mode's node
    gap = configuration_lid(p.case, "main").rectangles[0]
    piston = calibrate_epsilon(sweep, gap, 0.1)
    assert piston.mode == "piston" and piston.omega_n[0] < lo

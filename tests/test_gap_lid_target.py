"""``[mesh] gap_lid = {damping_ratio = ...}``: eps chosen for a target damping ratio of the
piston mode from a calibration sweep, on the two small boxes of the other lid tests."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from conftest import refusing_solvers

from simcat.app.loader import load_case
from simcat.case import EpsilonToCalibrate, GivenEpsilon
from simcat.errors import CaseError
from simcat.hydro.bem import bem_input_hash, sweep_siblings

CASE = """
name = "tiny_cal"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 0.5
gap_lid = {lid}
[hydrodynamics]
omega = {{start = 2.3, stop = 3.5, num = 17}}
headings = [90.0]
infinite_frequency = false
[[bodies]]
name = "b1"
hull = {{type = "box", length = 4.0, beam = 2.0, draft = 1.0}}
position = [0.0, -1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
[[bodies]]
name = "b2"
hull = {{type = "box", length = 4.0, beam = 2.0, draft = 1.0}}
position = [0.0, 1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
"""


def _write(tmp: Path, lid: str, name: str = "case.toml") -> Path:
    path = tmp / name
    path.write_text(textwrap.dedent(CASE.format(lid=lid)))
    return path


@pytest.mark.parametrize(("lid", "key"), [
    ("{damping_ratio = 0.0}", "mesh.gap_lid.damping_ratio"),
    ("{damping_ratio = 0.7}", "mesh.gap_lid.damping_ratio"),
    ("{damping_ratio = 0.1, epsilon = 0.02}", "mesh.gap_lid.epsilon"),
    ("{damping_ratio = 0.1, mode_frequency = -1.0}", "mesh.gap_lid.mode_frequency"),
    ("{damping_ratio = 0.1, mode = 'roll'}", "mesh.gap_lid.mode"),
    ("{damping_ratio = 0.1, mode = 'sloshing 0'}", "mesh.gap_lid.mode"),
    ("{epsilon = 0.02, mode = 'piston'}", "mesh.gap_lid.mode"),
])
def test_bad_target_is_named(tmp_path, lid, key):
    with pytest.raises(CaseError) as err:
        load_case(_write(tmp_path, lid))
    assert key in str(err.value)


def test_target_configurations(tmp_path):
    """The configuration keeps its name (the main one, with the connectors) and waits for its
    eps; every eps of the calibration sweep (default 0, 0.02, 0.05) is a derived one."""
    case = load_case(_write(tmp_path, "{damping_ratio = 0.1}"))
    got = [(c.name, c.base, c.gap_lid_epsilon) for c in case.configurations]
    assert got == [("main", None, EpsilonToCalibrate(0.1)), ("main_eps0", "main", GivenEpsilon(0.0)),
                   ("main_eps0p02", "main", GivenEpsilon(0.02)), ("main_eps0p05", "main", GivenEpsilon(0.05))]
    target = case.configurations[0]
    assert target.has_gap_lid and not target.in_sweep
    with pytest.raises(ValueError, match="damping ratio 0.1 is not calibrated yet"):
        target.epsilon   # noqa: B018 - the property refuses before the calibration
    assert sweep_siblings(case, "main") == ["main"]
    assert sweep_siblings(case, "main_eps0p02") == ["main_eps0", "main_eps0p02", "main_eps0p05"]


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    from simcat.app.pipeline import Pipeline

    tmp = tmp_path_factory.mktemp("target")
    case = load_case(_write(tmp, "{damping_ratio = 0.12}"))
    p = Pipeline(case, tmp / "results.h5")
    return dict(tmp=tmp, pipeline=p, db=p.database())


def test_chosen_eps_gives_the_target_damping(calibrated):
    """The piston mode (2.94 rad/s here) measured on the database solved at the chosen eps has
    the damping ratio asked for to 3% (measured 0.121 for 0.12: the line zeta_0 + s eps fitted
    on eps <= 0.05, s = 0.47, extrapolated to eps = 0.16), and far more than without the lid;
    the eps is stored with the database."""
    from simcat.freqdomain.gap import mode_damping

    p, db = calibrated["pipeline"], calibrated["db"]
    cal = p.calibrations["main"]
    assert cal.epsilons == (0.0, 0.02, 0.05) and np.all(np.diff(cal.zetas) > 0)
    assert db.gap_lid_epsilon == pytest.approx(cal.epsilon) and 0.05 < cal.epsilon < 0.5
    kp = db.probe_names.index(cal.probe)
    m = mode_damping(db.omega, db.diffraction_elevation[0, :, kp], near=cal.omega_n[0])
    assert m.zeta == pytest.approx(0.12, rel=0.03)
    assert m.zeta > 2 * cal.zetas[0]
    assert abs(m.omega_n - cal.omega_n[0]) < 0.1 * cal.omega_n[0]


def test_calibrated_eps_resolved_not_written_into_the_case(calibrated):
    """The chosen eps lives in the pipeline's resolved configuration; its case keeps the target
    uncalibrated. The resolved configuration keys its BEM as a case giving that eps would."""
    p, tmp = calibrated["pipeline"], calibrated["tmp"]
    cal = p.calibrations["main"]
    assert p.case.configuration("main").gap_lid_epsilon == EpsilonToCalibrate(0.12)
    resolved = p.configuration("main")
    assert resolved.gap_lid_epsilon == EpsilonToCalibrate(0.12, float(cal.epsilon))
    assert resolved.epsilon == pytest.approx(cal.epsilon)
    given = load_case(_write(tmp, f"{{epsilon = {float(cal.epsilon)!r}}}", name="given.toml"))
    assert given.configuration("main").gap_lid_epsilon == GivenEpsilon(float(cal.epsilon))
    assert bem_input_hash(p.case, resolved) == bem_input_hash(given, "main")
    with pytest.raises(ValueError, match="not calibrated yet"):
        bem_input_hash(p.case, "main")


def test_target_reused_and_unreachable_target_named(calibrated):
    """A second run reuses every database (the calibration gives the same eps, hence the same
    key); a target below the mode's own radiation damping is an error naming the key."""
    from simcat.app.pipeline import Pipeline

    path = calibrated["tmp"] / "results.h5"
    solvers = refusing_solvers("solved")
    again = Pipeline(load_case(_write(calibrated["tmp"], "{damping_ratio = 0.12}")), path, solvers=solvers)
    np.testing.assert_array_equal(again.database().radiation_damping, calibrated["db"].radiation_damping)
    low = Pipeline(load_case(_write(calibrated["tmp"], "{damping_ratio = 0.01}", name="low.toml")), path,
                   solvers=solvers)
    with pytest.raises(CaseError, match="mesh.gap_lid.damping_ratio.*below the mode's own"):
        low.database()


def test_named_mode_and_grid_that_does_not_resolve_it(calibrated):
    """``mode = "Sloshing  1"`` reads as "sloshing 1". Across the 0.6 m gap its band lies at
    5.1-8.8 rad/s, beyond the grid (2.3-3.5 rad/s): refused in one line naming the file, the key
    and the value, before any BEM work (the sweep is reused); the default, the piston, is what
    the other tests calibrate on (``cal.mode``)."""
    from simcat.app.pipeline import Pipeline

    assert calibrated["pipeline"].calibrations["main"].mode == "piston"
    path = _write(calibrated["tmp"], "{damping_ratio = 0.12, mode = 'Sloshing  1'}", name="sl.toml")
    case = load_case(path)
    assert case.mesh.gap_lid.mode == "sloshing 1"
    p = Pipeline(case, calibrated["tmp"] / "results.h5", solvers=refusing_solvers("solved"))
    with pytest.raises(CaseError) as err:
        p.database()
    text = str(err.value)
    assert str(path) in text and "mesh.gap_lid.mode" in text and "'sloshing 1'" in text
    assert "does not reach or resolve" in text and "\n" not in text

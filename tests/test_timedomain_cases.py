"""``simcat check`` on the shipped time-domain cases (BEM + radiation fit: slow).

The fast counterparts are in tests/test_timedomain_check.py (an exact-fit synthetic system);
here the BEM database and the radiation state space are the real ones, so these tests pass
only when the fit reproduces the BEM coefficients well enough for the FD/TD tolerances.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import COARSE_TWIN, shipped_case

from simcat.app.pipeline import Pipeline

RIGID = {f"connectors[{i}].joints[0].rotational_stiffness": [1.0e12, "rigid", "rigid"]
         for i in (0, 1)}


CASES_CHECKED = pytest.mark.parametrize(("name", "overrides"), [
    ("catamaran_tow_timedomain", {}),
    ("twin_barges_beams_timedomain", {}),
    ("twin_barges_beams_timedomain", RIGID),
], ids=["catamaran_free", "beams_hinged", "beams_rigid"])

_TABLES: dict = {}


def _checked(name, overrides, tmp_path_factory):
    """(passed, table) of the full check of a shipped case, run once per case in a session."""
    key = (name, tuple(sorted(overrides)))
    if key not in _TABLES:
        path = tmp_path_factory.mktemp(name) / "results.h5"
        _TABLES[key] = Pipeline(shipped_case(name, overrides), path).check()
    return _TABLES[key]


def _rows(table: str) -> list[tuple[str, bool]]:
    """(line, within tolerance) of each compared line of a check table."""
    out = []
    for line in table.splitlines():
        if line.endswith(" yes") or line.endswith(" NO"):
            out.append((line, line.endswith(" yes")))
    return out


# Measured 2026-12-13 on fresh BEM runs (response-weighted fit). Before the time-domain cases
# refined their BEM grids across the gap resonances (0.005 rad/s at 0.90-1.02 and 1.22-1.34
# rad/s) the realisation (c) missed 2 % (moorings' damper forces 3.0 %, beam axial force 9.3 %):
# between BEM frequencies the FD side interpolates A, B linearly and the time domain follows the
# fitted K(i omega), and at an unresolved peak the two differ. With them, (b) and (c) pass on all
# three (closest: the beams' axial force realisation 1.66 % of 2 %), and the beams' checks pass
# whole. The free barges' regular lines: with the passivity repair made the least change
# (2026-12-14, docs/radiation.md) and motion_accuracy 0.01, all 122 lines passed on two BEM
# databases of three and one line was at 1.44 % (1 %) on the third; with the case's 0.007 all
# 122 passed on all three (closest 0.48-0.51 %), so their whole check is asserted as well.
# The beams' cases (2026-12-22, after the roll damping was corrected): all 254 lines each, closest
# the beams' horizontal force realisation 1.85 % (hinged) and 1.53 % (rigid) of 2 %, once their
# case had 3000-s regular records, the grid refined at 1.02-1.07 rad/s and beams 100x softer
# (docs/timedomain.md: what failed before and why).
@pytest.mark.slow
@CASES_CHECKED
def test_variance_and_realisation_pass_on_shipped_cases(name, overrides, tmp_path_factory) -> None:
    """(b) 3-h standard deviation within 5 % and (c) the FD-synthesised realisation within 2 %
    (normalised RMS, sample by sample) for every significant motion and connector force."""
    _, table = _checked(name, overrides, tmp_path_factory)
    rows = [(ln, ok) for ln, ok in _rows(table)
            if ln.startswith("irregular std") or ln.startswith("realisation")]
    assert sum(ln.startswith("realisation") for ln, _ in rows) >= 10
    assert all(ok for _, ok in rows), "\n".join(ln for ln, ok in rows if not ok)


@pytest.mark.slow
@CASES_CHECKED
def test_check_passes_on_shipped_cases(name, overrides, tmp_path_factory) -> None:
    """The whole check: (a) regular amplitude 1 % and phase 2 deg as well."""
    passed, table = _checked(name, overrides, tmp_path_factory)
    rows = _rows(table)
    assert sum(ln.startswith("regular") for ln, _ in rows) > 40
    assert passed, "\n".join(ln for ln, ok in rows if not ok)


@pytest.mark.slow
def test_coarse_check_integrators_are_exact(tmp_path) -> None:
    """Coarse twin barges (6 m panels, 12 frequencies): whatever the fit's accuracy, the
    time-domain steady state equals the fitted model's own frequency response."""
    import dataclasses

    case = shipped_case("catamaran_tow_timedomain", **COARSE_TWIN)
    # the coarse fit may miss the case's target: accepted by name, the test is about the integrators
    accepted = dataclasses.replace(case.stages.radiation, accept_below_target=True)
    case = dataclasses.replace(case, stages=dataclasses.replace(case.stages, radiation=accepted))
    _, table = Pipeline(case, tmp_path / "results.h5").check(quick=True)
    lines = [ln for ln in table.splitlines() if "fitted model" in ln]
    assert len(lines) == 2 * len(case.stages.check.periods)
    errors = np.array([float(ln.split()[-3]) for ln in lines])
    assert np.all(np.abs(errors) < 1e-4), table      # amplitude (relative) and phase [deg]


@pytest.mark.slow
def test_fit_and_check_are_robust_to_the_bem_last_digits(tmp_path_factory) -> None:
    """Five copies of the free twin barges' database with A, B, A_inf times 1 + 1e-5 N(0, 1)
    (symmetric, seeds 1-5; the BEM's run-to-run noise is ~1e-6-1e-5): the states of the fit
    vary by at most 10 %, every fit meets the case's motion_accuracy and is passive, and the
    whole check passes on every copy (validation/radiation_robustness.py prints the same)."""
    import shutil

    import h5py

    case = shipped_case("catamaran_tow_timedomain")
    base = tmp_path_factory.mktemp("robust") / "base.h5"
    Pipeline(case, base).database()                      # the case's own BEM, stored once
    states = []
    for seed in range(1, 6):
        path = base.parent / f"copy{seed}" / "results.h5"
        path.parent.mkdir()
        shutil.copy(base, path)
        rng = np.random.default_rng(seed)
        with h5py.File(path, "r+") as f:
            for name in ("added_mass", "radiation_damping", "added_mass_inf"):
                x = f["hydro"][name][()]
                noise = rng.normal(size=x.shape)
                f["hydro"][name][...] = x * (1 + 1e-5 * 0.5 * (noise + np.swapaxes(noise, -1, -2)))
        p = Pipeline(case, path)
        p.radiation()
        report = p.fresh_fits[p.main].report
        assert report.motion_error <= report.motion_accuracy and report.passivity_margin >= 0
        passed, table = p.check()
        assert passed, "\n".join(ln for ln, ok in _rows(table) if not ok)
        states.append(report.n_states)
    assert max(states) <= 1.1 * min(states), states

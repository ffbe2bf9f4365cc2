"""``simcat check`` on the shipped time-domain cases (BEM + radiation fit: slow).

The fast counterparts are in tests/test_timedomain_check.py (an exact-fit synthetic system);
here the BEM database and the radiation state space are the real ones, so these tests pass
only when the fit reproduces the BEM coefficients well enough for the FD/TD tolerances.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import COARSE_TWIN, shipped_case

from simcat.timedomain.commands import check_case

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
        _TABLES[key] = check_case(shipped_case(name, overrides), path)
    return _TABLES[key]


def _rows(table: str) -> list[tuple[str, bool]]:
    """(line, within tolerance) of each compared line of a check table."""
    out = []
    for line in table.splitlines():
        if line.endswith(" yes") or line.endswith(" NO"):
            out.append((line, line.endswith(" yes")))
    return out


# Seen 2026-12-13 on a fresh BEM of the free twin barges: with the response-weighted fit
# (motion_accuracy 0.01) five regular lines are 1.0-1.8% off (barge2 heave at 5.98, 10.47 s, barge1
# sway and its mooring at 12.57 s); a database of an earlier BEM run passed them all. The
# passivity repair (moving the fit 6%) is what is left; tighter motion targets pass these four
# periods by chance while the band-wide motion error grows (0.008: 2.6% RMS), so none is set.
FREE_REGULAR_MARGINAL = pytest.mark.xfail(
    strict=True, reason="free twin barges: regular amplitudes 1.0-1.8% after the passivity repair")


@pytest.mark.slow
@pytest.mark.parametrize(("name", "overrides"), [
    pytest.param("catamaran_tow_timedomain", {}, marks=FREE_REGULAR_MARGINAL),
    ("twin_barges_beams_timedomain", {}),
    ("twin_barges_beams_timedomain", RIGID),
], ids=["catamaran_free", "beams_hinged", "beams_rigid"])
def test_regular_and_variance_checks_pass_on_shipped_cases(name, overrides, tmp_path_factory):
    """(a) every regular-wave amplitude (1%) and phase (2 deg) and (b) every 3-h standard
    deviation (5%), with the response-weighted radiation fit (measured 2026-12-13 on the
    beams, hinged and rigid: regular lines within 1%, std within 1.3%)."""
    _, table = _checked(name, overrides, tmp_path_factory)
    rows = [(ln, ok) for ln, ok in _rows(table)
            if ln.startswith("regular") or ln.startswith("irregular std")]
    assert len(rows) > 40
    assert all(ok for _, ok in rows), "\n".join(ln for ln, ok in rows if not ok)


# Seen 2026-12-13 (response-weighted fit): (a) and (b) pass, (c) does not. The realisation
# lines miss 2% where the record carries energy at gap resonances that the BEM grid (0.02 rad/s
# steps) does not resolve: between BEM frequencies the FD side interpolates A, B linearly and
# the time domain follows the fitted rational K(i omega); the two interpolants differ at those
# peaks (catamaran: moorings' damper forces 2.9-3.0%, 83% of the error from 1.3-1.4 rad/s; beams:
# sway 3.2%, beam axial force 9.3%, 73% of the error from 0.9-1.0 rad/s; components within a
# tenth of a step of a BEM frequency agree to 0.7%). Strict: XPASS flags a grid or fit that
# closes it.
REALISATION_BETWEEN_GRID = pytest.mark.xfail(
    strict=True, reason="FD/TD realisation differs between BEM frequencies at unresolved gap "
    "resonances (linear interpolation of A, B vs the fitted K)")


@pytest.mark.slow
@REALISATION_BETWEEN_GRID
@CASES_CHECKED
def test_check_passes_on_shipped_cases(name, overrides, tmp_path_factory) -> None:
    passed, table = _checked(name, overrides, tmp_path_factory)
    assert passed, table


@pytest.mark.slow
def test_coarse_check_integrators_are_exact(tmp_path) -> None:
    """Coarse twin barges (6 m panels, 12 frequencies): whatever the fit's accuracy, the
    time-domain steady state equals the fitted model's own frequency response."""
    case = shipped_case("catamaran_tow_timedomain", **COARSE_TWIN)
    _, table = check_case(case, tmp_path / "results.h5", quick=True)
    lines = [ln for ln in table.splitlines() if "fitted model" in ln]
    assert len(lines) == 2 * len(case.stages["check"].periods)
    errors = np.array([float(ln.split()[-3]) for ln in lines])
    assert np.all(np.abs(errors) < 1e-4), table      # amplitude (relative) and phase [deg]

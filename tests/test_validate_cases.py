"""The validation cases added for issue 28 (simcat.app.validate.modes, .twin_beams,
.drift_lid): each reference's check passes on a coarse mesh and fails for a wrong model."""

from __future__ import annotations

import numpy as np
import pytest


def test_quarter_sphere_hinge_radiates_nothing_and_an_offset_hinge_does(tmp_path):
    from simcat.app.validate.modes import quarter_sphere_hinge, zero_tolerance

    tol = zero_tolerance(24)
    centre = quarter_sphere_hinge(6, 24, tmp_path, omega=(1.0,))
    for key in ("added_mass", "coupling", "excitation"):
        assert centre[key] <= tol, (key, centre[key], tol)
    # the control: a hinge 2.5 m (R/2) off the centre moves the surface normally and must radiate
    offset = quarter_sphere_hinge(6, 24, tmp_path, hinge_x=2.5, omega=(1.0,))
    assert offset["added_mass"] > 10 * tol and offset["coupling"] > 10 * tol
    # C77 from the buoyancy moment being zero about the centre: 2.5 x the 24-gon's area deficit
    t = 2 * np.pi / 24
    assert centre["C77"] == pytest.approx(centre["C77_closed"], rel=2.5 * (1 - np.sin(t) / t))
    assert offset["C77"] != pytest.approx(offset["C77_closed"], rel=0.05)
    assert centre["M77"] == pytest.approx(centre["M77_closed"], rel=1e-12)
    assert not list(tmp_path.glob("*.gdf"))

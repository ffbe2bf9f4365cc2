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


class _Body:
    def __init__(self, y: float) -> None:
        self.reference_point = np.array([0.0, y, -0.95])


class _DB:
    bodies = (_Body(-34.215), _Body(34.215))


def test_twin_beam_linkage_holds_the_rigid_motions_and_the_relative_roll_about_the_joint_line():
    from simcat.app.validate.twin_beams import JOINT_Z, linkage_basis, rigid_basis
    from simcat.conventions import point_transform

    n, t = linkage_basis(_DB), rigid_basis(_DB)
    assert n.shape == (12, 7) and np.allclose(n.T @ n, np.eye(7), atol=1e-12)
    # every rigid motion of the pair is allowed by the linkage
    assert np.abs(t - n @ (n.T @ t)).max() < 1e-12
    # the one relative motion: barge2 turning about the joint line (y = 0, z = 2.1) against barge1
    about = np.array([0.0, 0.0, JOINT_Z])
    rel = np.zeros(12)
    rel[6:] = point_transform(_DB.bodies[1].reference_point - about) @ np.array([0, 0, 0, 1.0, 0, 0])
    assert np.abs(rel - n @ (n.T @ rel)).max() < 1e-12
    # with barge1 held, that relative roll is the only motion barge2 has left
    _, sv, vt = np.linalg.svd(n[:6])
    held = n @ vt[int(np.sum(sv > 1e-9)):].T
    assert held.shape == (12, 1)
    assert abs(abs(held[:, 0] @ rel) / np.linalg.norm(rel) - 1) < 1e-12


def test_hemisphere_drift_follows_the_waves_and_the_methods_agree(tmp_path):
    """An axisymmetric body's horizontal drift points along the waves: sway / surge = tan 30 deg
    for waves at 30 deg, to 1e-3 by pressure integration and far field (measured 1e-4 on the
    24-gon), to 5 % by the control surface (an axis-aligned box round the body: its error has a
    direction; measured 4 %); the control surface is near the far field already on 144 panels
    (2.0 % of the largest force, measured; 3 % asked)."""
    from simcat.app.validate.drift_lid import hemisphere_drift

    r = hemisphere_drift(6, 24, tmp_path)
    for method, tol in (("pressure", 1e-3), ("control_surface", 0.05), ("far_field", 1e-3)):
        d = r[method]
        big = np.abs(d[:, 0]) > 0.05 * np.abs(d[:, 0]).max()
        np.testing.assert_allclose(d[big, 1] / d[big, 0], np.tan(np.deg2rad(30.0)), rtol=tol)
    horizontal = np.abs(r["far_field"][:, :2]).max()
    assert np.abs(r["control_surface"][:, :2] - r["far_field"][:, :2]).max() / horizontal < 0.03
    assert not list(tmp_path.glob("*.gdf"))

"""The mean drift composes with hinge modes (issue 26, item 3; simcat.hydro.drift_modes): the
group's hulls are rigid pieces, each drift term takes the full motion (rigid + hinge), the
group's six rows are the pieces' summed and a hinge mode's own rows are NaN (not built)."""

from __future__ import annotations

import numpy as np
import pytest
from composition_fixtures import pair_raw
from conftest import shipped_case

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.conventions import point_transform
from simcat.errors import CaseError
from simcat.hydro.drift_modes import MODE_NAN_REASON

STIFF = 1e13
"""Hinge spring [N m/rad], 1e5 times the hinge's hydrostatic restoring on the tiny boxes."""


def _raos(tmp_path, name: str, raw: dict):
    folder = tmp_path / name
    folder.mkdir()
    return Pipeline(case_from_dict(raw, path=folder / "pair.toml"), folder / "results.h5").raos().raos["main"]


def test_a_stiff_hinge_gives_the_rigid_groups_drift(tmp_path) -> None:
    """The two boxes of the composition table as one group (tests/composition_fixtures.py): with a
    hinge 1e5 times stiffer than its hydrostatic restoring the hinge barely turns (q ~ 1e-8 of
    the free hinge's) and the group's drift is the rigid group's: pressure integration (all six
    rows: both turn about the group's reference point) and far field to 1e-6 of the largest
    (2e-9 measured); the control surfaces in surge, sway and yaw within 2 % (one box round the
    rigid group, one round each hull of the hinged one: 0.85 % measured). A free hinge changes
    the pressure integration's drift by more than 1 % (6 % measured): the hinge's motion is in
    it. The hinge's own row is NaN (not built), the rigid rows finite."""
    rigid = _raos(tmp_path, "rigid", pair_raw("group", "mean_drift"))
    raw = pair_raw("hinge", "mean_drift")
    raw["groups"][0]["modes"][0]["stiffness"] = STIFF
    stiff = _raos(tmp_path, "stiff", raw)
    free = _raos(tmp_path, "free", pair_raw("hinge", "mean_drift"))
    assert stiff.dof_names[-1] == "cat.hinge" and stiff.dof_names[:6] == rigid.dof_names
    for q, tol in (("mean_drift_pressure", 1e-6), ("mean_drift_far_field", 1e-6)):
        a, b = getattr(rigid, q), getattr(stiff, q)[..., :rigid.motion.shape[2]]
        assert np.abs(a - b).max() <= tol * np.abs(a).max(), q
    a, b = rigid.mean_drift_control_surface, stiff.mean_drift_control_surface
    for k in (0, 1, 5):
        assert np.abs(a[..., k] - b[..., k]).max() <= 0.02 * np.abs(a[..., [0, 1]]).max(), k
    p_rigid, p_free = rigid.mean_drift_pressure, free.mean_drift_pressure[..., :6]
    assert np.abs(p_free - p_rigid).max() > 0.01 * np.abs(p_rigid).max()
    for q in ("mean_drift_pressure", "mean_drift_control_surface", "mean_drift"):
        d = getattr(free, q)
        assert np.isnan(d[..., 6]).all() and np.isfinite(d[..., [0, 1, 5]]).all(), q
    assert free.mean_drift_method[6] == "pressure_integration"
    assert "not built" in MODE_NAN_REASON


def test_the_hinge_modes_drift_is_the_hinged_pairs(tmp_path) -> None:
    """The two boxes as one group with a hinge mode against the same boxes as two bodies tied by
    the hinge connector at the same line (the same panels; motions equal up to the connector's
    penalty, ~1e-6, tests/test_hydro_modes.py). The pair's drift is simcat's rigid-body drift of
    each box with its own motion, the relative rotation included; summed, moments moved to the
    group's reference point, it is the group's in surge, sway and yaw, which for closed hulls do
    not depend on how each turns at second order (Archimedes: a closed hull's still-water force
    is vertical whatever its displacement). Pressure integration to 1e-4 of the largest (the
    penalty), far field alike. The hinge turns: |q| > 1e-3 rad/m."""
    raw = pair_raw("hinge", "mean_drift")
    one = _raos(tmp_path, "one", raw)
    pair = pair_raw("mean_drift")
    pair["connectors"] = [{"name": "hinge", "type": "hinge", "body": "a", "body_b": "b",
                           "point": [0.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0]}]
    folder = tmp_path / "two"
    folder.mkdir()
    p2 = Pipeline(case_from_dict(pair, path=folder / "pair.toml"), folder / "results.h5")
    two, db2 = p2.raos().raos["main"], p2.database()
    assert np.abs(one.motion[..., 6]).max() > 1e-3
    R = np.array([0.0, 0.0, -0.5])                            # the group's combined G
    total = np.zeros(one.motion.shape[:2] + (6,))
    for b in db2.bodies:
        s = db2.body_slice(b.name)
        total += np.einsum("ji,bwj->bwi", point_transform(b.reference_point - R), two.mean_drift_pressure[..., s])
    d1 = one.mean_drift_pressure
    top = np.abs(d1[..., [0, 1]]).max()
    for k in (0, 1, 5):
        assert np.abs(d1[..., k] - total[..., k]).max() <= 1e-4 * top, k
    far1, far2 = one.mean_drift_far_field, two.mean_drift_far_field
    assert np.abs(far1 - far2).max() <= 1e-4 * np.abs(far2[..., :2]).max()


def test_the_hinges_second_order_kinematics() -> None:
    """simcat.hydro.drift_modes.hinge_terms: (1) the second-order displacement it adds, against
    the exact composition of rotation matrices (scipy) less the pieces' own (each hull turning
    about R by alpha + theta), by central differences at amplitude 1e-4 (to 1e-6); (2) a closed
    hull's still-water response to a small rigid displacement, against -C of the hydrostatics
    module with no mass (simcat.hydro.hydrostatics, tested on closed forms) in heave, roll and
    pitch, and no surge, sway or yaw force (Archimedes), to 1e-9."""
    from scipy.spatial.transform import Rotation

    from simcat.hydro.drift_modes import _second_order_difference

    rng = np.random.default_rng(5)
    a0, th0, x0 = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 10
    R, P = rng.normal(size=3) * 5, rng.normal(size=3) * 5
    eps = 1e-4

    def difference(e: float) -> np.ndarray:
        def rot(v):
            return Rotation.from_rotvec(e * v).as_matrix()
        exact = rot(a0) @ (rot(th0) @ (x0 - P) + P - R) + R
        return exact - (R + e * np.cross(th0, R - P) + rot(a0 + th0) @ (x0 - R))

    second = (difference(eps) + difference(-eps)) / (2 * eps**2)      # the odd orders cancel
    n = 6
    alpha, theta = np.zeros((3, n + 1)), np.zeros((3, n + 1))
    alpha[:, 1:4], theta[:, 4] = np.eye(3), th0               # x = [., alpha, q] with theta = q th0
    x = np.concatenate([[0.0], a0, [1.0], [0.0, 0.0]])
    delta = _second_order_difference(alpha, theta, R - P)
    mean = np.einsum("a,sac,c->s", x, delta, x)              # <.> of in-phase motions: half the product
    t, beta = 2 * mean[:3], 2 * mean[3:]
    np.testing.assert_allclose(t + np.cross(beta, x0 - R), second, rtol=0, atol=1e-6 * np.abs(second).max())

    errors = {}
    for size in (2.0, 1.0):
        response, expected = _box_response(size)
        scale = np.abs(expected).max()
        error = np.abs(response - expected) / scale
        assert error[[0, 1, 2, 5]].max() <= 1e-9, size     # linear integrands: exact
        errors[size] = error[3:5].max()
    assert errors[1.0] <= 0.01 and errors[2.0] / errors[1.0] >= 3.0, errors     # O(h^2)


def _box_response(panel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """A 40 x 10 x 5 m box's _still_response about a point off its axes, and what the
    hydrostatics module gives: -C (no mass) with the lever t x F0 of the buoyancy F0 about the
    fixed point (C's point moves with the body)."""
    from simcat.hydro.bem import prepare_bem
    from simcat.hydro.drift_modes import _still_response
    from simcat.hydro.hydrostatics import hydrostatic_stiffness

    case = shipped_case("newman_hinged_barges", mesh={"panel_size": panel_size, "symmetry": True},
                        hydrodynamics={"omega": [0.5], "headings": [180.0]}, bodies=[
                            {"name": "box", "hull": {"type": "box", "length": 40.0, "beam": 10.0, "draft": 5.0},
                             "position": [3.0, -2.0, 0.0], "center_of_gravity": [0.0, 0.0, -2.5],
                             "radii_of_gyration": [3.2, 11.6, 11.9]}], connectors=[])
    setup, (body,) = prepare_bem(case)
    mesh = setup.body.mesh
    ref = np.array([1.0, 0.5, -1.0])
    centres = np.asarray(mesh.faces_centers)
    response = _still_response(centres - ref, centres[:, 2], np.asarray(mesh.faces_normals),
                               np.asarray(mesh.faces_areas), rho=1025.0, g=9.81)
    (_, _, integrals), = body.hull_parts
    C = hydrostatic_stiffness(integrals, reference_point=ref, mass=0.0, center_of_gravity=np.zeros(3),
                              rho=1025.0, g=9.81)
    buoyancy = 1025.0 * 9.81 * integrals.volume
    expected = -C
    expected[3, 1] += buoyancy          # sway e_y: e_y x (rho g V e_z) = rho g V e_x
    expected[4, 0] -= buoyancy          # surge e_x: e_x x e_z = -e_y
    return response, expected


_SECOND_HINGE = {"name": "hinge2", "kind": "hinge", "point": [5.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0],
                 "body": "a", "body_b": "b"}


@pytest.mark.parametrize(("extra", "key", "other"), [
    ({"hydrodynamics": {"mean_drift": True, "qtf": {"strip": 0.5}}}, "hydrodynamics.qtf", "groups[0].modes"),
    ({"hydrodynamics": {"mean_drift": True}, "mesh": {"gap_lid": {"epsilon": 0.02}}}, "hydrodynamics.mean_drift",
     "mesh.gap_lid"),
    ({"hydrodynamics": {"mean_drift": True}, "wave_probes": [{"name": "p", "position": [0.0, 0.0]}]},
     "hydrodynamics.mean_drift", "wave_probes"),
    ({"hydrodynamics": {"mean_drift": True}, "second_hinge": True}, "hydrodynamics.mean_drift", "groups[0].modes"),
    ({"hydrodynamics": {"mean_drift": True}, "simulations": "newman"}, "simulations[0].drift_force",
     "groups[0].modes"),
], ids=["qtf", "gap_lid", "probes", "two_hinges", "newman"])
def test_what_the_hinge_drift_does_not_build_is_refused_by_name(extra, key, other, tmp_path) -> None:
    """The own QTF, the gap lid, the probes, a second hinge and a slow drift in the time domain
    (the hinge's own drift is not built) with hinge modes and the drift: refused when the case
    is read, naming the file, both keys and the value."""
    from composition_fixtures import FEATURES

    raw = pair_raw("hinge")
    for table, value in extra.items():
        if table == "second_hinge":
            raw["groups"][0]["modes"].append(dict(_SECOND_HINGE))
        elif table == "simulations":
            raw["simulations"] = [dict(s) for s in FEATURES["newman"]["simulations"]]
        else:
            raw[table] = {**raw.get(table, {}), **value} if isinstance(value, dict) else value
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=tmp_path / "pair.toml")
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"{tmp_path / 'pair.toml'}: {key}: ") and other in text and "(got " in text, text

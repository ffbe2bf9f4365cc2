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
from simcat.connectors import build_connectors
from simcat.conventions import point_transform
from simcat.errors import CaseError
from simcat.freqdomain import extra_damping, solve_rao
from simcat.hydro.bem import solve_case
from simcat.hydro.drift import far_field_drift, mean_drift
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


COARSE = {"mesh": {"panel_size": 4.0, "symmetry": True},
          "hydrodynamics": {"omega": np.linspace(0.3, 1.3, 6).tolist(), "headings": [180.0, 135.0],
                            "mean_drift": True}}


def test_the_hinge_modes_drift_is_the_hinged_pairs() -> None:
    """Newman's barge as one body with a hinge mode against the same two halves as two bodies
    tied by the hinge connector (tests/test_hydro_modes.py: the same panels, motions equal up to
    the connector's penalty, ~1e-6). The pair's drift is simcat's rigid-body drift of each half
    with its own motion, the relative rotation included; summed (moments moved to the group's
    reference point) it is the one body's in surge, sway and yaw, which do not depend on the
    point a body turns about (heave, roll and pitch do: docs/drift.md), to 1e-4 of the largest
    (the penalty); and the far fields (both of all bodies) the same."""
    one = shipped_case("newman_hinged_barge_mode", **COARSE)
    two = shipped_case("newman_hinged_barges", **COARSE)
    db1, db2 = solve_case(one), solve_case(two)
    rao1 = solve_rao(db1, extra_damping=extra_damping(one, db1)).motion
    rao2 = solve_rao(db2, build_connectors(two.stages.connectors, db2)).motion
    d1, d2 = mean_drift(db1.drift, rao1), mean_drift(db2.drift, rao2)
    R = db1.bodies[0].reference_point
    total = np.zeros(d1.shape[:2] + (6,))
    for b in db2.bodies:
        s = db2.body_slice(b.name)
        total += np.einsum("ji,bwj->bwi", point_transform(b.reference_point - R), d2[..., s])
    top = np.abs(d1[..., [0, 1]]).max()
    for k in (0, 1, 5):
        assert np.abs(d1[..., k] - total[..., k]).max() <= 1e-4 * top, k
    env = one.environment
    far1, far2 = (far_field_drift(db.drift, x, omega=db.omega, heading=db.heading, water_depth=env.water_depth,
                                  rho=env.rho, g=env.g) for db, x in ((db1, rao1), (db2, rao2)))
    assert np.abs(far1 - far2).max() <= 1e-4 * np.abs(far2[..., :2]).max()
    hinge = db1.dof_names.index("barge.hinge")
    assert np.abs(rao1[..., hinge]).max() > 0.1 * np.abs(rao1[..., 4]).max()    # the barge bends


@pytest.mark.parametrize(("extra", "key", "other"), [
    ({"hydrodynamics": {"mean_drift": True, "qtf": {"strip": 0.5}}}, "hydrodynamics.qtf", "groups[0].modes"),
    ({"hydrodynamics": {"mean_drift": True}, "mesh": {"gap_lid": {"epsilon": 0.02}}}, "hydrodynamics.mean_drift",
     "mesh.gap_lid"),
    ({"hydrodynamics": {"mean_drift": True}, "wave_probes": [{"name": "p", "position": [0.0, 0.0]}]},
     "hydrodynamics.mean_drift", "wave_probes"),
])
def test_what_the_hinge_drift_does_not_build_is_refused_by_name(extra, key, other, tmp_path) -> None:
    """The own QTF, the gap lid and the probes with hinge modes and the drift: refused when the
    case is read, naming the file, both keys and the value."""
    raw = pair_raw("hinge")
    for table, value in extra.items():
        raw[table] = {**raw.get(table, {}), **value} if isinstance(value, dict) else value
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=tmp_path / "pair.toml")
    text = str(err.value)
    assert text.startswith(f"{tmp_path / 'pair.toml'}: {key}: ") and other in text and "(got " in text

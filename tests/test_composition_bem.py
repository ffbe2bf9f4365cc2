"""Features compose, the BEM's and the frequency domain's pairs (tests/test_composition.py holds
the table): a group of
hulls (rigid, or with a hinge between them) with the gap lid, the wave probes, a second
configuration and the mean drift.

The physics statement of each: the BEM is linear in its boundary condition, so a group's rigid
motion (or its hinge mode) radiates the combination of its hulls' rigid-body fields, and its
generalised forces are the hulls' by virtual work. With X_h = T X (T from the geometry below,
not from simcat's own shape matrices), the group's database is T^T (.) T of the ungrouped
one's, solved on the same panels, to the linear solver's round-off (measured 1e-15 relative;
asserted 1e-10).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from composition_fixtures import pair_raw
from conftest import refusing_solvers

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline

ROUND_OFF = 1e-10
"""Relative to the largest entry: the same panels, the same linear solve, another right-hand side."""

P = np.array([0.0, 0.0, -0.5])
"""The group's reference point: its combined centre of gravity (both boxes' G at z = -0.5)."""

HULLS = {"a": np.array([0.0, -7.0, -0.5]), "b": np.array([0.0, 7.0, -0.5])}
"""Each box's reference point (its G), global [m]."""


def _skew(d: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


def transform(hinge: bool) -> np.ndarray:
    """T (12, 6 or 7): the boxes' DOFs about their own G per unit of the group's DOFs, from the
    geometry: a rigid motion (X, theta) about P moves a point r by X + theta x (r - P); the
    hinge (axis x through the origin), the relative angle of box b to box a, turns b by half
    of it and a by minus half (the group's rigid rotation is their mean)."""
    cols = 7 if hinge else 6
    T = np.zeros((12, cols))
    for i, (name, r) in enumerate(HULLS.items()):
        block = T[6 * i:6 * i + 6]
        block[:3, :3] = block[3:6, 3:6] = np.eye(3)
        block[:3, 3:6] = -_skew(r - P)                 # theta x d = -d x theta
        if hinge:
            turn = (0.5 if name == "b" else -0.5) * np.array([1.0, 0.0, 0.0])
            block[:3, 6] = np.cross(turn, r - np.zeros(3))
            block[3:6, 6] = turn
    return T


def _close(a, b, what: str, tol: float = ROUND_OFF) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, what
    err = np.abs(a - b).max() / np.abs(b).max()
    assert err <= tol, f"{what}: relative difference {err:.2e} above {tol:.0e}"


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """(features..., tag) -> (pipeline, database of its main configuration), solved once."""
    root = tmp_path_factory.mktemp("composition_bem")
    out: dict[tuple, tuple[Pipeline, object]] = {}

    def get(*features: str, raw: dict | None = None, tag: str = "") -> tuple[Pipeline, object]:
        name = (*features, tag)
        if name not in out:
            folder = root / ("_".join(features) + tag or "base")
            folder.mkdir()
            case = case_from_dict(raw if raw is not None else pair_raw(*features), path=folder / "pair.toml")
            p = Pipeline(case, folder / "results.h5")
            out[name] = (p, p.database())
        return out[name]
    return get


def _is_transform(group, hulls, T: np.ndarray, what: str) -> None:
    def matrices(x):
        return np.einsum("ip,...ij,jq->...pq", T, x, T)

    _close(group.added_mass, matrices(hulls.added_mass), f"{what}: added mass")
    _close(group.radiation_damping, matrices(hulls.radiation_damping), f"{what}: radiation damping")
    _close(group.excitation_force, hulls.excitation_force @ T, f"{what}: excitation force")
    _close(group.mass_matrix, T.T @ hulls.mass_matrix @ T, f"{what}: mass matrix")
    _close(group.hydrostatic_stiffness, T.T @ hulls.hydrostatic_stiffness @ T, f"{what}: hydrostatics")


@pytest.mark.parametrize("feature", ["gap_lid", "probes"])
@pytest.mark.parametrize("group", ["group", "hinge"])
def test_a_group_with_the_lid_or_probes_is_the_transform_of_its_hulls(group, feature, solved) -> None:
    """group x gap_lid, group x probes, hinge x gap_lid, hinge x probes: the group solved with
    the lid (or probes) by the direct method equals the rigid (and hinge) transform of its
    hulls solved apart with the same lid (probes): A, B, F, M, C, and the probes' radiated
    elevation per unit group motion is the hulls' combined, the incident + diffracted the
    same."""
    _, hulls = solved(feature)
    _, grouped = solved(group, feature)
    T = transform(group == "hinge")
    assert len(grouped.dof_names) == T.shape[1]
    if feature == "gap_lid":
        assert grouped.gap_lid_epsilon == hulls.gap_lid_epsilon == 0.02
    _is_transform(grouped, hulls, T, f"{group} x {feature}")
    if feature == "probes":
        assert grouped.probe_names == hulls.probe_names == ("p1",)
        _close(grouped.radiation_elevation, np.einsum("ip,wij->wpj", T, hulls.radiation_elevation),
               "radiated elevation at the probe")
        _close(grouped.diffraction_elevation, hulls.diffraction_elevation, "diffracted elevation")


def _with_group_configuration(feature: str) -> dict:
    raw = pair_raw("configurations", feature)
    assert [c["name"] for c in raw["configurations"]] == ["pair", "single", "cat"]
    return raw


@pytest.mark.parametrize("group", ["group", "hinge"])
def test_a_configuration_of_the_group_equals_the_groups_own_solve(group, solved, tmp_path) -> None:
    """configurations x group, configurations x hinge: beside the boxes apart (`pair`, the main
    one) and box a alone, a configuration `cat` of the group is derived from the pair's BEM
    (no solve of its own); its database and RAOs equal those of the group solved as the only
    configuration (its own BEM of the joined hulls)."""
    alone_p, alone = solved(group)
    raw = _with_group_configuration(group)
    folder = tmp_path / "both"
    folder.mkdir()
    p = Pipeline(case_from_dict(raw, path=folder / "pair.toml"), folder / "results.h5")
    p.database("pair")
    p.database("single")
    both = Pipeline(p.case, p.path, solvers=refusing_solvers("configuration cat was solved, not derived"))
    derived = both.database("cat")
    assert derived.dof_names == alone.dof_names
    _is_transform(derived, alone, np.eye(len(alone.dof_names)), f"configurations x {group}")
    run = both.raos()      # every configuration: the default of [frequency_domain]
    ref = alone_p.raos()
    _close(run.raos["cat"].motion, ref.raos["main"].motion, f"configurations x {group}: RAOs",
           tol=1e-9)
    assert run.raos["single"].dof_names[0] == "a.surge" and np.isfinite(run.raos["single"].motion).all()


def test_a_groups_mean_drift_is_its_hulls_about_the_groups_point(solved) -> None:
    """group x mean_drift: the group's near-field drift operator (the quadratic forms Q_i in
    [1, X]) equals its hulls' summed, each hull's DOFs taken about the group's reference point
    (T stacks two identities): all six rows, to round-off. About its own G instead, a hull's
    heave, roll and pitch rows take the other convention of docs/drift.md (the body turns
    about its reference point), so that point matters, as documented."""
    raw = pair_raw("mean_drift")
    raw["hydrodynamics"]["omega"] = {"start": 0.5, "stop": 1.1, "num": 3}
    raw["hydrodynamics"]["headings"] = [135.0]
    del raw["radiation"]                  # no fit wanted: three frequencies are enough here
    hulls_raw = copy.deepcopy(raw)
    for body, r in zip(hulls_raw["bodies"], HULLS.values(), strict=True):
        position = r - np.array([0.0, 0.0, -0.5])            # the hull frame's origin
        body["reference_point"] = [float(x) for x in P - position]
    _, hulls = solved("mean_drift", raw=hulls_raw, tag="_about_P")
    group_raw = pair_raw("group", "mean_drift")
    group_raw["hydrodynamics"] = raw["hydrodynamics"]
    del group_raw["radiation"]
    _, grouped = solved("group", "mean_drift", raw=group_raw, tag="_coarse")
    T = np.vstack([np.eye(6), np.eye(6)])
    Tx = np.zeros((13, 7))
    Tx[0, 0] = 1.0
    Tx[1:, 1:] = T
    mapped = np.einsum("ip,hwiab,ac,bd->hwpcd", T, hulls.drift.quadratic, Tx, Tx)
    for i, dof in enumerate(grouped.dof_names):
        _close(grouped.drift.quadratic[:, :, i], mapped[:, :, i], f"group x mean_drift: {dof}")


@pytest.mark.parametrize("feature", ["gap_lid", "probes"])
def test_the_lines_act_on_the_lid_and_probe_database(feature, tmp_path) -> None:
    """gap_lid x moorings, probes x moorings (frequency domain; the time domain refuses probe
    records with lines, and runs the lid's database like any other): the moored RAOs are the
    lid's (probes') database solved with the spring tie plus the lines' linearised stiffness at
    their equilibrium and their dynamics beyond it (the stored ``mooring_dynamics/``), to
    round-off, and the lines move them (sway by more than 5 % of its peak:
    nearly taut lines); the elevation at the probes is the incident + diffracted wave plus the wave
    radiated by the moored motions."""
    from simcat.app.moorings import mooring_impedance, mooring_statics, with_mooring_stiffness
    from simcat.freqdomain import extra_damping, solve_rao

    p = Pipeline(case_from_dict(pair_raw(feature, "moorings"), path=tmp_path / "pair.toml"),
                 tmp_path / "results.h5")
    rao = p.raos().raos["main"]
    db, conn = p.database(), p.connectors()
    assert db.water_depth == 60.0 and db.probe_positions is not None
    if feature == "gap_lid":
        assert db.gap_lid_epsilon == 0.02
    _, k_lines = mooring_statics(p)
    damping = extra_damping(p.case, db, conn)
    excess = mooring_impedance(p).impedance(db.omega, without=k_lines)     # the lines' dynamics
    moored = solve_rao(db, with_mooring_stiffness(conn, k_lines, tuple(db.dof_names)), extra_damping=damping,
                       extra_impedance=excess)
    free = solve_rao(db, conn, extra_damping=damping)
    _close(rao.motion, moored.motion, f"{feature} x moorings: motions", tol=1e-9)
    sway = [db.dof_names.index("a.sway"), db.dof_names.index("b.sway")]
    change = np.abs(rao.motion[..., sway] - free.motion[..., sway]).max()
    assert change > 0.05 * np.abs(free.motion[..., sway]).max()      # measured 6.6 % (lid)
    radiated = np.einsum("wdp,bwd->bwp", db.radiation_elevation, rao.motion)
    _close(rao.wave_elevation, db.diffraction_elevation + radiated, f"{feature} x moorings: probes",
           tol=1e-9)

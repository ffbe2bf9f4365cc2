"""The [[connectors]] case table, the shipped twin-barges case, superelement files, results file."""

from __future__ import annotations

import textwrap
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from connectors_fixtures import two_body_db

from simcat.app.loader import case_from_dict, load_case
from simcat.app.results.connectors import read_connector_items, write_connectors
from simcat.app.results.file import update
from simcat.case import with_overrides
from simcat.connectors import (
    Superelement,
    build_connectors,
    read_superelement,
    write_superelement,
)
from simcat.connectors.case import ConnectorSpec, attachment_points
from simcat.conventions import dof_names, point_transform
from simcat.errors import CaseError

CASES = Path(__file__).resolve().parents[1] / "cases"

HEAD = """
[hydrodynamics]
omega = { start = 0.2, stop = 1.0, num = 3 }

[[bodies]]
name = "fore"
position = [20.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.5, 11.5, 11.5]
hull = { type = "box", length = 40.0, beam = 10.0, draft = 5.0 }

[[bodies]]
name = "aft"
position = [-20.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.5, 11.5, 11.5]
hull = { type = "box", length = 40.0, beam = 10.0, draft = 5.0 }
"""

BEAM = """
[[connectors]]
name = "tie"
type = "beam"
axial_stiffness = 1.0e10
bending_stiffness = [1.0e11, 2.0e11]
torsional_stiffness = 5.0e10
mass_per_length = 10.0
nodes = [{ name = "a", position = [-5.0, 0.0, 1.0], body = "aft" },
         { name = "m", position = [0.0, 0.0, 1.0] },
         { name = "b", position = [5.0, 0.0, 1.0], body = "fore" }]
elements = [{ nodes = ["a", "m"] }, { nodes = ["m", "b"], mass_per_length = 20.0 }]
"""


def _write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(HEAD) + textwrap.dedent(text), encoding="utf-8")
    return path


def _db(case):
    bodies = [SimpleNamespace(name=b.name, reference_point=b.reference_point_global, hulls=(b.name,))
              for b in case.bodies]
    return SimpleNamespace(dof_names=tuple(n for b in case.bodies for n in dof_names(b.name)),
                           bodies=tuple(bodies))


def test_unknown_keys_name_file_and_key(tmp_path):
    path = _write(tmp_path, BEAM + "axial_stifness = 1.0\n")
    with pytest.raises(CaseError, match="not a known key") as info:
        load_case(path)
    assert (info.value.file, info.value.key) == (str(path), "connectors[0].axial_stifness")
    path = _write(tmp_path, BEAM.replace('body = "fore" }', 'body = "fore", colour = 1 }'))
    with pytest.raises(CaseError, match="not a known key") as info:
        load_case(path)
    assert (info.value.file, info.value.key) == (str(path), "connectors[0].nodes[2].colour")


def test_bad_values_name_file_key_and_value(tmp_path):
    path = _write(tmp_path, BEAM.replace("axial_stiffness = 1.0e10", "axial_stiffness = -1.0e10"))
    with pytest.raises(CaseError, match="must be > 0") as info:
        load_case(path)
    assert (info.value.key, info.value.value) == ("connectors[0].axial_stiffness", -1.0e10)
    assert str(path) in str(info.value) and "-10000000000.0" in str(info.value)
    path = _write(tmp_path, BEAM.replace('body = "fore"', 'body = "bow"'))
    with pytest.raises(CaseError, match="names no body") as info:
        load_case(path)
    assert (info.value.key, info.value.value) == ("connectors[0].nodes[2].body", "bow")
    path = _write(tmp_path, """
        [[connectors]]
        name = "se"
        type = "matrix"
        file = "missing.npz"
        bodies = ["fore"]
        """)
    with pytest.raises(CaseError, match="no such superelement file") as info:
        load_case(path)
    assert info.value.key == "connectors[0].file" and "missing.npz" in str(info.value.value)
    path = _write(tmp_path, """
        [[connectors]]
        name = "sp"
        type = "spring"
        body = "fore"
        point = [0, 0, 0]
        stiffness = [1.0, 2.0, -3.0, 0.0, 0.0, 0.0]
        """)
    with pytest.raises(CaseError, match=">= 0") as info:
        load_case(path)
    assert info.value.key == "connectors[0].stiffness"
    path = _write(tmp_path, BEAM.replace('type = "beam"', 'type = "rope"'))
    with pytest.raises(CaseError, match="must be one of") as info:
        load_case(path)
    assert (info.value.key, info.value.value) == ("connectors[0].type", "rope")
    path = _write(tmp_path, BEAM + '\n[[connectors.joints]]\nnodes = ["a", "m"]\n'
                  'rotational_stiffness = [0.0, "stiff", 1.0]\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert info.value.key == "connectors[0].joints[0].nodes"    # not coincident: rejected first


@pytest.mark.parametrize(("kind", "what"), [("beam", "frame model"), ("matrix", "superelement"),
                                            ("spring", "point")])
def test_attachment_points_of_a_spec_without_its_geometry_name_file_and_key(kind, what):
    # a spec built by hand (not from a case table) may lack what its kind attaches by
    spec = ConnectorSpec(name="tie", kind=kind, file="case.toml", key="connectors[2]", bodies=("a", "b"))
    with pytest.raises(CaseError, match=rf"^case\.toml: connectors\[2\]: {kind} connector 'tie' has no {what}$"):
        attachment_points(spec)


def test_beam_table_reads_sections_and_element_overrides(tmp_path):
    case = load_case(_write(tmp_path, BEAM))
    (spec,) = case.stages.connectors
    assert spec.kind == "beam" and spec.bodies == ("aft", "fore") and spec.master_nodes == (0, 2)
    e1, e2 = spec.model.elements
    assert e1.section.mass_per_length == 10.0 and e2.section.mass_per_length == 20.0
    np.testing.assert_array_equal(e2.section.bending_stiffness, [1e11, 2e11])
    conn = build_connectors(case.stages.connectors, _db(case))
    # Rigid-body mass of the tie: 10 kg/m x 5 m + 20 kg/m x 5 m.
    np.testing.assert_allclose(conn.mass[0, 0] + conn.mass[6, 6] + 2 * conn.mass[0, 6], 150.0, rtol=1e-12)


def test_twin_barges_case_hinged_and_rigid():
    case = load_case(CASES / "twin_barges_beams.toml")
    specs = case.stages.connectors
    assert [s.name for s in specs] == ["beam_aft", "beam_fore"]
    for s in specs:
        pos = s.model.node_positions
        np.testing.assert_allclose(np.ptp(pos[:, 1]), 41.0)                  # across the 41 m gap
        np.testing.assert_allclose(pos[:, 2], 2.1)                            # at deck level
        assert np.all(np.linalg.norm(np.diff(pos[[0, 1]], axis=0), axis=1) == 20.5)
    db = _db(case)

    def zeros(conn):
        K = conn.stiffness
        d = 1 / np.sqrt(np.diag(K))
        w = np.linalg.eigvalsh(K * d[:, None] * d[None, :])
        return int(np.sum(w < 1e-11 * w[-1]))

    hinged = build_connectors(specs, db)
    # 6 rigid-body modes of the pair + 1: the barges roll against each other (beams fold).
    assert zeros(hinged) == 7
    overrides = {f"connectors[{i}].joints[0].rotational_stiffness": [1.0e12, "rigid", "rigid"]
                 for i in range(2)}
    rigid_case = case_from_dict(with_overrides(case.raw, overrides), path=case.path)
    rigid = build_connectors(rigid_case.stages.connectors, db)
    assert zeros(rigid) == 6
    # The barges rolling against each other by +-1 rad about their centres of gravity, with the
    # sway that keeps the gap (deck 3.05 m above the CG): the beams fold freely when hinged; with
    # C = 1e12 each middle joint turns by 2 rad, 2 beams x C x 2^2 (less the beams' own series
    # compliance, C a / 4EI ~ 5e-8).
    fold = np.zeros(12)
    fold[[1, 3, 7, 9]] = [3.05, 1.0, -3.05, -1.0]
    assert abs(fold @ hinged.stiffness @ fold) < 1e-12 * np.abs(hinged.stiffness).max()
    np.testing.assert_allclose(fold @ rigid.stiffness @ fold, 2 * 1.0e12 * 2**2, rtol=1e-5)


@pytest.mark.parametrize("suffix", [".npz", ".txt"])
def test_matrix_superelement_reproduces_the_beam(tmp_path, suffix):
    case = load_case(_write(tmp_path, BEAM))
    db = _db(case)
    beam = build_connectors(case.stages.connectors, db)
    it = beam.items[0]
    write_superelement(tmp_path / f"tie{suffix}", Superelement(
        node_names=it.master_nodes, node_positions=it.master_coordinates, stiffness=it.stiffness,
        mass=it.mass, damping=it.damping))
    se = read_superelement(tmp_path / f"tie{suffix}")
    np.testing.assert_array_equal(se.stiffness, it.stiffness)     # repr round-trips exactly
    case2 = load_case(_write(tmp_path, f"""
        [[connectors]]
        name = "tie"
        type = "matrix"
        file = "tie{suffix}"
        bodies = ["aft", "fore"]
        """, name="case2.toml"))
    conn = build_connectors(case2.stages.connectors, db)
    np.testing.assert_array_equal(conn.stiffness, beam.stiffness)
    np.testing.assert_array_equal(conn.mass, beam.mass)
    assert conn.force_names == beam.force_names


def test_superelement_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("nodes 1\na 0 0 0\nstiffness\n" + "1 0 0 0 0 0\n" * 5, encoding="utf-8")
    with pytest.raises(CaseError, match="needs 6 rows") as info:
        read_superelement(bad)
    assert info.value.file == str(bad)
    np.savez(tmp_path / "bad.npz", node_names=np.array(["a"]), node_positions=np.zeros((1, 3)),
             stiffness=np.diag([1.0, 1, 1, 1, 1, -1]), mass=np.eye(6))
    with pytest.raises(CaseError, match="positive semi-definite") as info:
        read_superelement(tmp_path / "bad.npz")
    assert info.value.key == "stiffness"


def test_results_file_layout_units_and_round_trip(tmp_path):
    db = two_body_db(names=("aft", "fore"))
    case = load_case(_write(tmp_path, BEAM + """
        [[connectors]]
        name = "mooring"
        type = "spring"
        body = "fore"
        point = [40.0, 0.0, 0.0]
        stiffness = [1.0e5, 1.0e5, 0.0, 0.0, 0.0, 1.0e7]
        damping = [1.0e4, 1.0e4, 0.0, 0.0, 0.0, 0.0]

        [[connectors]]
        name = "pin"
        type = "hinge"
        body = "fore"
        body_b = "aft"
        point = [0.0, 0.0, 0.0]
        axis = [0.0, 1.0, 0.0]
        """))
    conn = build_connectors(case.stages.connectors, db)
    path = tmp_path / "results.h5"
    with update(path) as f:
        write_connectors(f, conn)
    with h5py.File(path, "r") as f:
        g = f["connectors"]
        np.testing.assert_array_equal(g["mass"][()], conn.mass)
        np.testing.assert_array_equal(g["stiffness"][()], conn.stiffness)
        np.testing.assert_array_equal(g["damping"][()], conn.damping)
        assert set(g) >= {"mass", "stiffness", "damping", "tie", "mooring", "pin"}

        def check_units(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert "units" in obj.attrs, name

        g.visititems(check_units)
        assert g["tie/slave_transform"].shape == (6, 12)
        items = read_connector_items(f)
    assert [i.name for i in items] == ["tie", "mooring", "pin"]
    assert items[1].master_bodies == ("fore", "earth")
    np.testing.assert_array_equal(items[0].stiffness, conn.items[0].stiffness)
    assert items[0].slave_nodes == ("m",)


def test_rigidly_tied_twin_barges_move_as_the_catamaran_barge():
    """The beams with rigid joints tie the twin barges of catamaran_tow into its catamaran group:
    mass and hydrostatics of the pair plus K_c, M_c give the group's rigid response."""
    from simcat.hydro.bodies import body_matrices, configuration_bodies

    cat = load_case(CASES / "catamaran_tow.toml")

    def db_of(configuration):
        bodies = configuration_bodies(cat, configuration)
        mass, stiffness = body_matrices(bodies, rho=cat.environment.rho, g=cat.environment.g)
        return SimpleNamespace(dof_names=tuple(n for b in bodies for n in dof_names(b.name)),
                               bodies=tuple(b.info() for b in bodies), mass_matrix=mass,
                               hydrostatic_stiffness=stiffness)

    twin, group = db_of("twin"), db_of("catamaran")
    case = load_case(CASES / "twin_barges_beams.toml")
    overrides = {f"connectors[{i}].joints[0].rotational_stiffness": ["rigid"] * 3 for i in range(2)}
    specs = case_from_dict(with_overrides(case.raw, overrides), path=case.path).stages.connectors
    on_twin, on_group = build_connectors(specs, twin), build_connectors(specs, group)
    # On the group both beam ends move with one body: no stiffness, only the beams' 820 kg.
    assert np.abs(on_group.stiffness).max() < 1e-14 * np.abs(on_twin.stiffness).max()
    np.testing.assert_allclose(on_group.mass[0, 0], 2 * 41.0 * 10.0, rtol=1e-12)
    ref = group.bodies[0].reference_point
    G = np.vstack([point_transform(b.reference_point - ref) for b in twin.bodies])
    force = np.random.default_rng(20).normal(size=12) * 1e6
    for omega in (0.3, 0.8, 1.4):
        z_twin = -omega**2 * (twin.mass_matrix + on_twin.mass) + twin.hydrostatic_stiffness + on_twin.stiffness
        z_group = (-omega**2 * (group.mass_matrix + on_group.mass) + group.hydrostatic_stiffness
                   + on_group.stiffness)
        x = np.linalg.solve(z_twin, force)
        q = np.linalg.solve(z_group, G.T @ force)
        # The beams' own compliance against the barges' inertia and buoyancy: 4e-6 measured.
        assert np.linalg.norm(x - G @ q) < 2e-5 * np.linalg.norm(x)


def _docs_hinge_entry() -> dict:
    import tomllib

    text = (Path(__file__).resolve().parents[1] / "docs" / "connectors.md").read_text(encoding="utf-8")
    block = text.split("## Newman's hinged barges", 1)[1].split("```toml", 1)[1].split("```", 1)[0]
    return tomllib.loads(block)


def test_newman_hinge_entry_of_the_docs_through_the_run_stage(tmp_path):
    """The [[connectors]] entry docs/connectors.md gives for newman_hinged_barges.toml, run by the
    connectors stage on a stored (hand-made, BEM-free) database."""
    import tomllib

    from simcat.app.pipeline import Pipeline
    from simcat.app.results.hydro import write_hydrodb
    from simcat.hydro.bem import bem_input_hash
    from simcat.hydro.bodies import body_matrices, configuration_bodies
    from simcat.hydro.database import HydroDB

    path = CASES / "newman_hinged_barges.toml"
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    raw.update(_docs_hinge_entry())
    case = case_from_dict(raw, path=path)
    bodies = configuration_bodies(case)
    mass, stiffness = body_matrices(bodies, rho=case.environment.rho, g=case.environment.g)
    n, nw, nb = 12, len(case.hydrodynamics.omega), len(case.hydrodynamics.heading)
    db = HydroDB(dof_names=tuple(x for b in bodies for x in dof_names(b.name)),
                 bodies=tuple(b.info() for b in bodies), omega=case.hydrodynamics.omega,
                 heading=np.deg2rad(case.hydrodynamics.heading), added_mass=np.zeros((nw, n, n)),
                 radiation_damping=np.zeros((nw, n, n)), excitation_force=np.zeros((nb, nw, n), complex),
                 hydrostatic_stiffness=stiffness, mass_matrix=mass, added_mass_inf=np.zeros((n, n)))
    results = tmp_path / "results.h5"
    with update(results) as f:
        write_hydrodb(f, db, key=bem_input_hash(case))
    Pipeline(case, results).connectors()
    with h5py.File(results, "r") as f:
        K = f["connectors/stiffness"][()]
        assert f["connectors/hinge"].attrs["kind"] == "hinge"
    np.testing.assert_array_equal(K, build_connectors(case.stages.connectors, db).stiffness)
    # Hinged: the pair's 6 rigid-body modes and the relative pitch about the hinge cost nothing.
    w = np.linalg.eigvalsh(K)
    assert int(np.sum(np.abs(w) < 1e-12 * w.max())) == 7
    fold = np.concatenate([point_transform(b.reference_point) @ np.r_[0, 0, 0, 0, s, 0]
                           for b, s in zip(db.bodies, (1.0, -1.0), strict=True)])
    assert abs(fold @ K @ fold) < 1e-12 * np.abs(K).max()


def test_rigid_beams_tie_the_twin_barges_into_one_body_in_waves(twin_barge_db):
    """Frequency domain with the BEM database of the twin barges (coarse mesh, shared fixture):
    with rigid joints the tied pair responds as one rigid body whose hydrodynamics are the pair's
    projected onto its rigid motions (the catamaran barge, without a second BEM solve's noise)."""
    db = twin_barge_db
    case = load_case(CASES / "twin_barges_beams.toml")
    overrides = {f"connectors[{i}].joints[0].rotational_stiffness": ["rigid"] * 3 for i in range(2)}
    specs = case_from_dict(with_overrides(case.raw, overrides), path=case.path).stages.connectors
    conn = build_connectors(specs, db)
    G = np.vstack([point_transform(b.reference_point) for b in db.bodies])
    for k, omega in enumerate(db.omega):
        Z = (-omega**2 * (db.mass_matrix + db.added_mass[k]) - 1j * omega * db.radiation_damping[k]
             + db.hydrostatic_stiffness)
        Z_tied = Z - omega**2 * conn.mass + conn.stiffness
        Z_one = G.T @ (Z - omega**2 * conn.mass) @ G
        # the rigid beams make Z_tied stiff (condition ~1e12): a plain solve carried round-off
        # of 1.4e-5-5.3e-5 that varied from run to run with the BEM's last digits (capytaine's
        # parallel sums) and crossed the bound in one CI run; a diagonally scaled solve with one
        # step of iterative refinement leaves 5e-6-1e-5 (3 runs)
        d = 1.0 / np.sqrt(np.abs(np.diag(Z_tied)))
        scaled = d[:, None] * Z_tied * d[None, :]
        for force in db.excitation_force[:, k]:
            x = d * np.linalg.solve(scaled, d * force)
            x = x + d * np.linalg.solve(scaled, d * (force - Z_tied @ x))
            q = np.linalg.solve(Z_one, G.T @ force)
            # The beams' compliance (and that round-off): bound 5e-5.
            assert np.linalg.norm(x - G @ q) < 5e-5 * np.linalg.norm(G @ q)

"""``[mesh] gap_lid`` and ``[[wave_probes]]``: reading, keys of the stored databases, the eps
sweep through the pipeline, and the probes' elevation against Capytaine's own."""

from __future__ import annotations

import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import refusing_solvers

from simcat.app.loader import load_case
from simcat.case import GivenEpsilon, NoLid
from simcat.errors import CaseError
from simcat.hydro.bem import bem_input_hash

CASE = """
name = "tiny_gap"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 0.5
{mesh}
[hydrodynamics]
omega = [2.0, 2.9]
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
[[configurations]]
name = "pair"
members = ["b1", "b2"]
[[configurations]]
name = "one"
members = ["b1"]
{extra}
"""


def write(tmp_path: Path, mesh: str = "", extra: str = "", name: str = "case.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(CASE.format(mesh=mesh, extra=extra)))
    return path


def test_sweep_gives_a_configuration_per_eps(tmp_path):
    case = load_case(write(tmp_path, "gap_lid = {epsilon = [0.0, 0.02, 0.05], taper = 0.1}"))
    got = [(c.name, c.gap_lid_epsilon, c.base) for c in case.configurations]
    assert got == [("pair", GivenEpsilon(0.0), None), ("pair_eps0p02", GivenEpsilon(0.02), "pair"),
                   ("pair_eps0p05", GivenEpsilon(0.05), "pair"),
                   ("one", NoLid(), None)]       # the single box has no gap: no lid, solved once
    assert [c.epsilon for c in case.configurations] == [0.0, 0.02, 0.05, None]
    assert [c.in_sweep for c in case.configurations] == [True, True, True, False]
    assert case.mesh.gap_lid.taper == 0.1
    single = load_case(write(tmp_path, "gap_lid = {epsilon = 0.03}"))
    assert [c.gap_lid_epsilon for c in single.configurations] == [GivenEpsilon(0.03), NoLid()]


@pytest.mark.parametrize(
    ("mesh", "extra", "key", "value"),
    [
        ("gap_lid = {epsilon = -0.1}", "", "mesh.gap_lid.epsilon", "-0.1"),
        ('gap_lid = {epsilon = "small"}', "", "mesh.gap_lid.epsilon", "'small'"),
        ("gap_lid = {epsilon = [0.02, 0.02]}", "", "mesh.gap_lid.epsilon", None),
        ("gap_lid = {epsilon = []}", "", "mesh.gap_lid.epsilon", None),
        ("gap_lid = {epsilon = 0.02, damping = 1}", "", "mesh.gap_lid.damping", None),
        ("gap_lid = {epsilon = 0.02, taper = 0.7}", "", "mesh.gap_lid.taper", "0.7"),
        ("gap_lid = {epsilon = 0.02, extent = [[1.0, 0.0, -0.3, 0.3]]}", "", "mesh.gap_lid.extent[0]", None),
        ("gap_lid = {epsilon = 0.02, extent = [[0.0, 1.0, -0.3]]}", "", "mesh.gap_lid.extent[0]", None),
        ("gap_lid = {epsilon = 0.02, extent = [[-1.0, 1.0, -1.0, 1.0]]}", "", "mesh.gap_lid.extent[0]",
         "[-1.0, 1.0, -1.0, 1.0]"),
        ("gap_lid = {epsilon = 0.02}\nlid = true", "", "mesh.gap_lid", None),
        ("", "[[wave_probes]]\nposition = [0.0, 0.0, 0.0]", "wave_probes[0].position", None),
        ("", "[[wave_probes]]\nposition = [0.0, 0.0]\nheight = 1", "wave_probes[0].height", None),
        ("", "[[wave_probes]]\nname = 'a'\nposition = [0.0, 0.0]\n[[wave_probes]]\nname = 'a'\n"
             "position = [1.0, 0.0]", "wave_probes[1].name", "'a'"),
    ],
)
def test_bad_gap_lid_and_probes_are_named(tmp_path, mesh, extra, key, value):
    path = write(tmp_path, mesh, extra)
    with pytest.raises(CaseError) as err:
        load_case(path)
    text = str(err.value)
    assert str(path) in text and key in text, text
    if value is not None:
        assert value in text, text


def test_no_gap_anywhere_is_refused(tmp_path):
    text = CASE.format(mesh="gap_lid = {epsilon = 0.02}", extra="")
    text = text.replace('members = ["b1", "b2"]', 'members = ["b1"]')
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(CaseError, match="finds no gap"):
        load_case(path)


def test_a_mistyped_panel_size_is_refused_before_meshing(tmp_path):
    """The lid's extent comes from the hull meshes: a panel size that would need billions of
    panels is a case error naming mesh.panel_size, not a memory error (found by the fuzz test)."""
    text = CASE.format(mesh="gap_lid = {epsilon = 0.02}", extra="").replace(
        "panel_size = 0.5", "panel_size = 5e-07")
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(CaseError, match="would have") as err:
        load_case(path)
    assert "mesh.panel_size" in str(err.value) and "5e-07" in str(err.value)


def test_input_hash_follows_the_lid_and_the_probes(tmp_path):
    plain = load_case(write(tmp_path, "", name="a.toml"))
    sweep = load_case(write(tmp_path, "gap_lid = {epsilon = [0.0, 0.05]}", name="b.toml"))
    other = load_case(write(tmp_path, "gap_lid = {epsilon = [0.0, 0.02]}", name="c.toml"))
    taper = load_case(write(tmp_path, "gap_lid = {epsilon = [0.0, 0.05], taper = 0.2}", name="d.toml"))
    probes = load_case(write(tmp_path, "", "[[wave_probes]]\nposition = [0.0, 0.0]", name="e.toml"))
    h = {n: bem_input_hash(c, "pair") for n, c in
         (("plain", plain), ("sweep", sweep), ("other", other), ("taper", taper), ("probes", probes))}
    assert len(set(h.values())) == 4 and h["sweep"] == h["other"]      # eps = 0 in both
    assert h["taper"] != h["sweep"] and h["plain"] != h["sweep"] and h["probes"] != h["plain"]
    assert bem_input_hash(sweep, "pair_eps0p05") != bem_input_hash(other, "pair_eps0p02")
    # the configuration without a gap keeps the no-lid key: its stored database is reused
    assert bem_input_hash(sweep, "one") == bem_input_hash(plain, "one")


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    from simcat.app.pipeline import Pipeline

    tmp = tmp_path_factory.mktemp("gap")
    case = load_case(write(tmp, "gap_lid = {epsilon = [0.0, 0.05]}"))
    path = tmp / "results.h5"
    p = Pipeline(case, path)
    dbs = {n: p.database(n) for n in ("pair", "pair_eps0p05")}
    return dict(tmp=tmp, case=case, path=path, dbs=dbs, pipeline=p)


def test_sweep_stored_with_eps_and_reused(solved):
    from simcat.app.pipeline import Pipeline

    with h5py.File(solved["path"], "r") as f:
        assert f["hydro"].attrs["gap_lid_epsilon"] == 0.0
        assert f["configurations/pair_eps0p05/hydro"].attrs["gap_lid_epsilon"] == 0.05
        assert f["hydro/diffraction_elevation"].shape == (1, 2, 11)
        assert f["hydro/probe_positions"].shape == (11, 3)

    again = Pipeline(solved["case"], solved["path"],
                     solvers=refusing_solvers("a stored database was solved again"))
    for n in ("pair", "pair_eps0p05"):
        db = again.database(n)
        np.testing.assert_array_equal(db.radiation_damping, solved["dbs"][n].radiation_damping)
        assert db.gap_lid_epsilon == solved["dbs"][n].gap_lid_epsilon


def test_changed_eps_solves_only_the_new_one(solved):
    from simcat.app.pipeline import Pipeline
    from simcat.hydro.bem import solve_sweep

    case = load_case(write(solved["tmp"], "gap_lid = {epsilon = [0.0, 0.02]}", name="c2.toml"))
    asked = []

    def spy(case, configurations, **kw):
        asked.append([c.name for c in configurations])
        return solve_sweep(case, configurations, **kw)

    p = Pipeline(case, solved["path"], solvers=refusing_solvers("solve_case", solve_sweep=spy))
    assert p.database("pair").gap_lid_epsilon == 0.0         # eps = 0: the stored one
    db = p.database("pair_eps0p02")
    assert asked == [["pair_eps0p02"]] and db.gap_lid_epsilon == 0.02


def test_rao_wave_elevation_written(solved):
    p = solved["pipeline"]
    from simcat.freqdomain.case import FrequencyDomainSpec

    run = p.raos(FrequencyDomainSpec(configurations=("pair", "pair_eps0p05")))
    with h5py.File(solved["path"], "r") as f:
        eta = f["rao/wave_elevation"][()]
        assert eta.shape == (1, 2, 11) and np.iscomplexobj(eta)
        assert f["rao/probe_positions"].shape == (11, 3)
        np.testing.assert_allclose(f["rao/probe_positions"][:, 1], 0.0)      # the gap's centreline
        lid = f["configurations/pair_eps0p05/rao/wave_elevation"][()]
    # beam sea on a pair symmetric fore and aft: the centreline's elevation is symmetric in x
    np.testing.assert_allclose(np.abs(eta[..., ::-1]), np.abs(eta), rtol=1e-3)
    # near the piston mode (2.9 rad/s) the lid lowers the gap's elevation
    assert np.abs(lid[0, 1]).max() < np.abs(eta[0, 1]).max()
    assert run.raos["pair"].wave_elevation is not None


def test_probe_elevation_is_capytaines_at_eps_zero(solved):
    """At eps = 0 the lid carries no source, so the elevation at the probes is Capytaine's own
    (compute_free_surface_elevation of its no-lid results, plus the incident wave), on the lid
    (at its collocation points and between them) and off it."""
    import capytaine as cpt

    from simcat.hydro.bem import _join, build_bem_model
    from simcat.hydro.bodies import configuration_bodies
    from simcat.hydro.gaplid import configuration_lid, direct_model, solve_frequency

    case = solved["case"]
    bodies = configuration_bodies(case, "pair")
    model = build_bem_model(case, bodies, symmetry=False)
    hull = _join([m for b in bodies for m in b.meshes])
    lid = configuration_lid(case, "pair")
    dm = direct_model(model.body, hull, lid, ())    # no symmetry, as Capytaine solves it here
    pts = np.vstack([lid.mesh.centers[:3], [[0.37, 0.11, 0.0], [-1.9, -0.2, 0.0]],
                     [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [-2.5, -1.0, 0.0]]])
    w, beta = 2.9, np.pi / 2
    sol = solve_frequency(dm, omega=w, headings=np.array([beta]), epsilons=[0.0], weight=None,
                          depth=np.inf, rho=1025.0, g=9.81, probes=pts)
    solver = cpt.BEMSolver()
    dif = solver.solve(cpt.DiffractionProblem(body=model.body, wave_direction=beta, omega=w, rho=1025.0))
    incident = np.exp(1j * (w**2 / 9.81) * pts[:, 1])
    ref = solver.compute_free_surface_elevation(pts[:, :2], dif) + incident
    np.testing.assert_allclose(sol.diffraction_elevation[0, 0], ref, rtol=1e-6, atol=1e-8)
    dof = list(model.body.dofs)[1]
    rad = solver.solve(cpt.RadiationProblem(body=model.body, radiating_dof=dof, omega=w, rho=1025.0))
    ref = solver.compute_free_surface_elevation(pts[:, :2], rad)
    np.testing.assert_allclose(sol.radiation_elevation[0, 1], ref, rtol=1e-6, atol=1e-8 * np.abs(ref).max())


def test_probes_without_a_lid(tmp_path):
    """[[wave_probes]] alone: every configuration is solved by the same path without lid
    panels, its database equal to Capytaine's (same matrices) and carrying the probes."""
    from simcat.hydro.bem import solve_case

    probes = "[[wave_probes]]\nname = 'side'\nposition = [0.0, 1.0]\n[[wave_probes]]\nposition = [5.0, 0.0]"
    case = load_case(write(tmp_path, "", probes))
    plain = load_case(write(tmp_path, "", name="plain.toml"))
    assert [c.gap_lid_epsilon for c in case.configurations] == [NoLid(), NoLid()]
    assert not any(c.has_gap_lid for c in case.configurations)
    db = solve_case(case, "one")
    ref = solve_case(plain, "one")
    assert db.probe_names == ("side", "probe2") and db.diffraction_elevation.shape == (1, 2, 2)
    np.testing.assert_allclose(db.radiation_damping, ref.radiation_damping, rtol=1e-6,
                               atol=1e-9 * np.abs(ref.radiation_damping).max())
    # far from a small box in long-ish waves the elevation is close to the incident wave's
    assert np.all(np.abs(np.abs(db.diffraction_elevation[0, 0, 1]) - 1.0) < 0.2)

"""Guards against silent nonsense: a BEM too large for the machine, and sea states the database
cannot drive (energy outside its frequency band, headings outside its headings, a ramp as long
as the run).

Each refusal names the file, the key and the value, and leaves nothing written. The BEM cases
here are tiny (one or two small boxes, tens of panels, a few frequencies); the limits are
lowered with monkeypatch where a refusal of a real-size mesh would cost a real-size BEM to lift.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
from conftest import CASES, shipped_case

import simcat.app.guards as guards
import simcat.hydro.meshing as meshing
from simcat.app.cli import main
from simcat.app.loader import load_case
from simcat.app.pipeline import Pipeline
from simcat.app.solvers import Solvers
from simcat.case import BodySpec, Hull
from simcat.errors import CaseError
from simcat.hydro.bem import find_symmetry
from simcat.hydro.cost import estimate_bem_cost, predicted_planes
from simcat.hydro.meshing import hull_mesh, lid_mesh_for

BOX = """
name = "box"
[mesh]
panel_size = {panel_size}
[hydrodynamics]
omega = [0.5, 0.8, 1.1]
headings = [90.0]
[[bodies]]
name = "box"
hull = {{type = "box", length = 20.0, beam = 8.0, draft = 2.0}}
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [2.5, 6.0, 6.0]
"""
"""One 20 x 8 x 2 m box: 28 panels at 4 m (6 x 2 on the bottom, 1 panel deep)."""


def _write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _nothing_written(out: Path) -> None:
    """No results file, no temporary of one, no figures (the lock file may stand)."""
    assert not (out / "results.h5").exists()
    assert not list(out.glob("results.h5.*.tmp"))
    assert not (out / "figures").exists()


# -- the cost of the BEM ---------------------------------------------------------------------------
def _spec(name: str, hull: Hull, position=(0.0, 0.0, 0.0)) -> BodySpec:
    return BodySpec(name=name, hull=hull, position=np.array(position, float),
                    center_of_gravity=np.zeros(3), reference_point=np.zeros(3), mass=None,
                    radii_of_gyration=np.ones(3), inertia_matrix=None)


@pytest.mark.parametrize("lid", [False, True])
def test_panel_counts_and_symmetry_are_those_of_the_meshes(lid: bool) -> None:
    """The estimate counts exactly the panels meshing builds (boxes, omitted faces, cylinders,
    lids) and predicts the planes the BEM finds, without meshing."""
    box = Hull("box", length=30.0, beam=9.0, draft=3.0)
    arrangements = {
        "twin": [_spec("a", box, (0, -12, 0)), _spec("b", box, (0, 12, 0))],
        "offset": [_spec("a", box, (3, -12, 0)), _spec("b", box, (0, 12, 0))],
        "hinged": [_spec("f", Hull("box", length=15.0, beam=9.0, draft=3.0, omit_faces=("aft",)), (7.5, 0, 0)),
                   _spec("r", Hull("box", length=15.0, beam=9.0, draft=3.0, omit_faces=("fore",)), (-7.5, 0, 0))],
        "spar": [_spec("s", Hull("cylinder", radius=4.0, draft=10.0)), _spec("a", box, (0, -15, 0)),
                 _spec("b", box, (0, 15, 0))],
        "one_side": [_spec("a", box, (0, -12, 0))],
    }
    for name, hulls in arrangements.items():
        meshes = [hull_mesh(h, panel_size=2.5) for h in hulls]
        lids = [lid_mesh_for(h, panel_size=2.5, z=-0.3).translated(h.position) for h in hulls] if lid else []
        joined = meshes[0]
        for m in meshes[1:]:
            joined = joined.join(m)
        lid_mesh = None
        for m in lids:
            lid_mesh = m if lid_mesh is None else lid_mesh.join(m)
        raw = {"mesh": {"panel_size": 2.5, "lid": lid, "lid_z": -0.3},
               "hydrodynamics": {"omega": [0.5], "headings": [0.0]},
               "bodies": [{"name": h.name, "position": h.position.tolist(),
                           "center_of_gravity": [0.0, 0.0, -1.0], "radii_of_gyration": [3.0, 8.0, 8.0],
                           "hull": {"type": h.hull.kind, **({"radius": h.hull.radius, "draft": h.hull.draft}
                                                            if h.hull.kind == "cylinder" else
                                                            {"length": h.hull.length, "beam": h.hull.beam,
                                                             "draft": h.hull.draft,
                                                             "omit_faces": list(h.hull.omit_faces)})}}
                          for h in hulls]}
        from simcat.app.loader import case_from_dict

        cost = estimate_bem_cost(case_from_dict(raw, path=Path("arrangement.toml")))
        assert cost.panels == len(joined.faces) + sum(len(m.faces) for m in lids), name
        assert cost.planes == find_symmetry(joined, lid_mesh), name
        assert predicted_planes(hulls) == cost.planes


def test_shipped_cases_are_well_within_the_limits() -> None:
    for path in sorted(CASES.glob("*.toml")):
        case = load_case(path)
        for config in case.configurations:
            cost = estimate_bem_cost(case, config.name)
            assert 0 < cost.panels <= 2_000 and cost.memory < 1e9, (path.name, config.name)
            assert guards.bem_refusal(case, cost, configuration=config.name,
                                      memory=guards.machine_memory()) is None


def test_a_tiny_panel_size_is_refused_before_meshing(tmp_path, monkeypatch, capsys) -> None:
    """panel_size = 0.05 on a 20 x 8 x 2 m box: 108,800 panels and ~450 GB of matrices (two
    planes of symmetry): refused (the CLI: one line naming the file, mesh.panel_size and 0.05),
    no hull meshed, nothing written."""
    path = _write(tmp_path, BOX.format(panel_size=0.05))
    case = load_case(path)
    cost = estimate_bem_cost(case)
    assert cost.panels == 400 * 160 + 2 * 160 * 40 + 2 * 400 * 40 == 108_800
    # 2.4 x 16 n^2 with two planes (simcat.hydro.cost.MATRIX_EQUIVALENTS), 11 MB, 16 n a problem
    problems = 3 * (6 + 1) + 6   # 3 frequencies x (6 DOFs + 1 heading), and omega = inf
    assert cost.planes == ("xOz", "yOz") and cost.memory == pytest.approx(
        2.4 * 16 * 108_800**2 + 11e6 + problems * 16 * 108_800)

    def no_meshing(*args, **kwargs):
        raise AssertionError("a hull was meshed before the cost guard")

    monkeypatch.setattr(meshing, "box_mesh", no_meshing)
    out = tmp_path / "out"
    with pytest.raises(CaseError) as info:
        Pipeline(case, out / "results.h5").database()
    message = str(info.value)
    assert str(path) in message and "mesh.panel_size" in message and "(got 0.05)" in message
    assert f"{cost.panels:,} panels" in message and "--force" in message
    assert info.value.key == "mesh.panel_size" and info.value.value == 0.05
    for command in ("bem", "run"):
        assert main([command, str(path), "--out", str(out)]) == 1
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and str(path) in err and "mesh.panel_size" in err and "0.05" in err
    _nothing_written(out)


def test_more_memory_than_the_machine_has_is_refused(tmp_path, monkeypatch, capsys) -> None:
    path = _write(tmp_path, BOX.format(panel_size=4.0))
    monkeypatch.setattr(guards, "machine_memory", lambda: 1000.0)
    out = tmp_path / "out"
    assert main(["bem", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert str(path) in err and "mesh.panel_size" in err and "(got 4.0)" in err
    assert "more than the machine's 1 kB" in err and "28 panels" in err
    _nothing_written(out)


def test_force_solves_and_a_stored_database_is_reused_without_it(tmp_path, monkeypatch, capsys,
                                                                caplog) -> None:
    """Above the (lowered) panel limit: refused; --force solves it, with the estimate logged;
    later commands reuse the stored database without --force; a changed case is refused again."""
    monkeypatch.setattr(guards, "PANEL_LIMIT", 20)
    path = _write(tmp_path, BOX.format(panel_size=4.0))
    out = tmp_path / "out"
    assert main(["--quiet", "bem", str(path), "--out", str(out)]) == 1
    assert "28 panels, above the limit of 20" in capsys.readouterr().err
    _nothing_written(out)
    caplog.set_level(logging.INFO, logger="simcat")
    assert main(["bem", str(path), "--out", str(out), "--force", "--quiet"]) == 0
    assert "configuration 'main': BEM of 28 panels" in caplog.text
    assert "--force: solving a BEM above the limits" in caplog.text
    assert (out / "results.h5").is_file()
    assert main(["rao", str(path), "--out", str(out), "--no-figures"]) == 0
    assert "stored BEM database reused" in caplog.text
    changed = _write(tmp_path, BOX.format(panel_size=4.0).replace("1.1]", "1.2]"))
    assert main(["bem", str(changed), "--out", str(out)]) == 1
    assert "above the limit of 20" in capsys.readouterr().err


def test_every_bem_run_logs_its_estimate(tmp_path, caplog) -> None:
    caplog.set_level(logging.INFO, logger="simcat")
    case = load_case(_write(tmp_path, BOX.format(panel_size=4.0)))
    Pipeline(case, tmp_path / "results.h5").database()
    line = next(r.getMessage() for r in caplog.records if "BEM of" in r.getMessage())
    assert "28 panels" in line and "estimated peak memory" in line and "time ~" in line
    assert "dense 28^2 complex128 matrices" in line


def test_a_large_mesh_file_names_the_file(tmp_path, monkeypatch, capsys) -> None:
    mesh = meshing.box_mesh(length=20.0, beam=8.0, draft=2.0, panel_size=2.0)
    gdf = tmp_path / "box.gdf"
    with gdf.open("w") as f:
        f.write(f"box\n1.0 9.81\n0 0\n{len(mesh.faces)}\n")
        for face in mesh.faces:
            for v in mesh.vertices[face]:
                f.write(f"{v[0]:.6f} {v[1]:.6f} {v[2]:.6f}\n")
    text = BOX.format(panel_size=4.0).replace(
        'hull = {type = "box", length = 20.0, beam = 8.0, draft = 2.0}',
        'hull = {type = "mesh", file = "box.gdf"}\nmass = 328000.0\nallow_mass_mismatch = true')
    path = _write(tmp_path, text)
    monkeypatch.setattr(guards, "PANEL_LIMIT", 50)
    out = tmp_path / "out"
    assert main(["bem", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert str(path) in err and "bodies[0].hull.file" in err and str(gdf) in err
    assert f"{len(mesh.faces)} panels" in err
    _nothing_written(out)


# -- sea states the database cannot drive ----------------------------------------------------------
TD = "catamaran_tow_timedomain"
"""Band 0.2-1.5 rad/s, headings 180, 135, 90 deg (interpolated between, never beyond)."""


def _simulation(**keys) -> dict:
    return {"name": "sea", "waves": "jonswap", "hs": 2.0, "tp": 9.0, "heading": 90.0,
            "duration": 600.0, "dt": 0.2, **keys}


def test_a_sea_above_the_band_is_an_error(tmp_path, capsys) -> None:
    """JONSWAP Tp 3 s: its energy lies above the BEM's 1.5 rad/s, where the excitation is zero
    (the motions would be exactly 0): an error at load time."""
    with pytest.raises(CaseError) as info:
        shipped_case(TD, simulations=[_simulation(tp=3.0)])
    message = str(info.value)
    assert str(CASES / f"{TD}.toml") in message and "simulations[0].tp" in message
    assert "(got 3.0)" in message and "above" in message and "0.2-1.5 rad/s" in message
    lost = float(message.split(" % of the sea's variance")[0].split(": ")[-1])
    assert lost > 90
    # the shipped sea (Tp 9 s) loses 3.7 %: above the 1 % limit as well
    with pytest.raises(CaseError, match=r"simulations\[0\]\.tp: 3\.7 % .*\(got 9\.0\)"):
        shipped_case(TD, simulations=[_simulation()])
    # through the CLI: one line, nothing written
    text = (CASES / f"{TD}.toml").read_text().replace("tp = 9.0\ngamma = 3.3\nheading = 90.0\nseed = 1\n"
                                                      "allow_outside_band = true",
                                                      "tp = 3.0\ngamma = 3.3\nheading = 90.0\nseed = 1")
    assert "tp = 3.0" in text
    (tmp_path / "catamaran_tow.toml").write_text((CASES / "catamaran_tow.toml").read_text())
    path = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(path) in err and "simulations[0].tp" in err and "3.0" in err
    assert not out.exists()


def test_allow_outside_band_warns_how_much_is_lost(tmp_path, monkeypatch, caplog) -> None:
    case = shipped_case(TD, simulations=[_simulation(allow_outside_band=True)])
    caplog.set_level(logging.WARNING, logger="simcat")

    class StopError(Exception):
        pass

    def stop(self, spec):
        raise StopError

    monkeypatch.setattr(Pipeline, "simulation_key", stop)   # the first step after the check
    with pytest.raises(StopError):   # the warning comes before any BEM or fit
        Pipeline(case, tmp_path / "results.h5").simulate()
    assert not (tmp_path / "results.h5").exists()
    warning = next(r.getMessage() for r in caplog.records if r.levelno == logging.WARNING)
    assert "simulations[0]" in warning and "3.7 % of the sea's variance" in warning
    assert "allow_outside_band = true" in warning and "0.2-1.5 rad/s" in warning


def test_a_regular_wave_outside_the_band_and_check_periods(tmp_path) -> None:
    with pytest.raises(CaseError) as info:
        shipped_case(TD, simulations=[{"name": "sea", "waves": "regular", "height": 1.0,
                                       "period": 3.0, "heading": 90.0, "duration": 600.0}])
    assert "simulations[0].period" in str(info.value) and "(got 3.0)" in str(info.value)
    with pytest.raises(CaseError) as info:
        shipped_case(TD, {"check.periods": [6.0, 60.0]})
    message = str(info.value)
    assert str(CASES / f"{TD}.toml") in message and "check.periods" in message and "(got 60.0)" in message
    with pytest.raises(CaseError) as info:
        shipped_case(TD, {"check.irregular": {"waves": "jonswap", "hs": 2.0, "tp": 4.0}})
    assert "check.irregular.tp" in str(info.value) and "(got 4.0)" in str(info.value)


def test_a_heading_outside_the_database_is_an_error_at_load_time() -> None:
    """Today it failed after the radiation fit, naming no file or key."""
    with pytest.raises(CaseError) as info:
        shipped_case(TD, simulations=[_simulation(heading=45.0)])
    message = str(info.value)
    assert str(CASES / f"{TD}.toml") in message and "simulations[0].heading" in message
    assert "(got 45.0)" in message and "[180, 135, 90] deg" in message
    with pytest.raises(CaseError, match=r"check\.heading: .*\(got 30\.0\)"):
        shipped_case(TD, {"check.heading": 30.0})
    # the spread sea of the beams' case on its parent's beam-sea database alone
    with pytest.raises(CaseError) as info:
        shipped_case("twin_barges_beams_timedomain", {"hydrodynamics.headings": [90.0]})
    assert "simulations[1].spreading_headings" in str(info.value) and "(got 112.5)" in str(info.value)
    # between two headings: interpolated, accepted
    shipped_case(TD, simulations=[_simulation(heading=100.0, allow_outside_band=True)])


def test_a_ramp_as_long_as_the_run_is_an_error() -> None:
    with pytest.raises(CaseError) as info:
        shipped_case(TD, simulations=[_simulation(ramp=600.0, allow_outside_band=True)])
    message = str(info.value)
    assert str(CASES / f"{TD}.toml") in message and "simulations[0].ramp" in message
    assert "(got 600.0)" in message and "duration = 600 s" in message


IMPORTED = """
name = "imported"
[environment]
water_depth = 120.0
[[bodies]]
name = "box"
hull = {type = "box", length = 20.0, beam = 8.0, draft = 2.0}
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [2.5, 6.0, 6.0]
[hydrodynamics]
source = "db.nc"
[[simulations]]
name = "sea"
waves = "regular"
height = 1.0
period = 8.0
heading = 0.0
duration = 200.0
dt = 0.2
"""


def test_an_imported_database_is_checked_before_the_fit(tmp_path, capsys) -> None:
    """A database given by [hydrodynamics] source is known only once read: the pipeline checks
    the seas on it before the radiation fit, and writes nothing."""
    from simcat.hydro.database import BodyInfo, HydroDB
    from simcat.io.capytaine import write_capytaine
    from simcat.io.common import rigid_dof_names

    nw, omega = 4, np.array([0.4, 0.7, 1.0, 1.3])
    size = np.array([1e5, 1e5, 1e5, 1e7, 1e7, 1e7])
    eye = np.eye(6) * size
    db = HydroDB(dof_names=rigid_dof_names(("box",)),
                 bodies=(BodyInfo("box", np.array([0.0, 0.0, -0.5]), np.array([0.0, 0.0, -0.5]),
                                  np.array([0.0, 0.0, -1.0]), 320.0, 328000.0, ("box",)),),
                 omega=omega, heading=np.deg2rad([90.0, 180.0]), added_mass=np.stack([eye] * nw),
                 radiation_damping=np.stack([eye * 0.1] * nw),
                 excitation_force=np.ones((2, nw, 6), complex) * 1e5, hydrostatic_stiffness=eye * 0.01,
                 mass_matrix=eye, added_mass_inf=eye, froude_krylov_force=np.ones((2, nw, 6), complex),
                 diffraction_force=np.zeros((2, nw, 6), complex), water_depth=120.0, rho=1025.0, g=9.81)
    write_capytaine(db, tmp_path / "db.nc")
    path = _write(tmp_path, IMPORTED)
    case = load_case(path)      # heading 0 deg: not checked yet, the database is not read

    def no_fit(*args, **kwargs):
        raise AssertionError("fitted before the seas were checked")

    solvers = Solvers(fit=no_fit)
    out = tmp_path / "out"
    with pytest.raises(CaseError) as info:
        Pipeline(case, out / "results.h5", solvers=solvers).simulate()
    message = str(info.value)
    assert str(path) in message and "simulations[0].heading" in message and "(got 0.0)" in message
    assert "[90, 180] deg" in message and "db.nc" in message
    assert main(["simulate", str(path), "--out", str(out)], solvers=solvers) == 1
    assert "simulations[0].heading" in capsys.readouterr().err
    _nothing_written(out)
    # a period outside the imported band (0.4-1.3 rad/s)
    path = _write(tmp_path, IMPORTED.replace("heading = 0.0", "heading = 90.0")
                  .replace("period = 8.0", "period = 20.0"))
    with pytest.raises(CaseError, match=r"simulations\[0\]\.period: .*0\.4-1\.3 rad/s.*\(got 20\.0\)"):
        Pipeline(load_case(path), out / "results.h5", solvers=solvers).simulate()
    _nothing_written(out)

"""The time-domain case tables, the shipped time-domain cases and the CLI commands."""

from __future__ import annotations

import re
import shutil
import tomllib

import h5py
import numpy as np
import pytest
from conftest import CASES, shipped_case
from timedomain_synthetic import synthetic_system

from simcat.app.cli import main
from simcat.app.loader import case_from_dict, load_case
from simcat.case import resolve_extends, with_overrides
from simcat.errors import CaseError, KeyedError
from simcat.timedomain.case import SeaSpec


@pytest.mark.parametrize("name", ["catamaran_tow", "twin_barges_beams"])
def test_timedomain_cases_extend_their_originals(name: str) -> None:
    """The time-domain case is the original (every table, by ``extends``) plus springs to the
    earth appended to its connectors, [check], [radiation] and [[simulations]], and, where the
    original's grid does not already resolve the gap resonances, the original's frequencies
    with finer steps added (and its headings with those its spread sea needs); the file holds
    nothing else."""
    own = tomllib.loads((CASES / f"{name}_timedomain.toml").read_text())
    assert own["extends"] == f"{name}.toml"
    assert set(own) - {"hydrodynamics", "set"} == {"extends", "name", "description", "connectors",
                                                   "check", "radiation", "simulations"}
    # set: only the beams' section stiffness (the time domain's precision, docs/timedomain.md)
    assert all(re.fullmatch(r"connectors\[\d\]\.(axial|bending|torsional)_stiffness", k)
               for k in own.get("set", {}))
    original = load_case(CASES / f"{name}.toml").raw
    td = load_case(CASES / f"{name}_timedomain.toml").raw
    assert set(td) - set(original) <= {"connectors", "check", "radiation", "simulations"}
    assert td["radiation"]["weighting"] == "response"
    for key in set(original) - {"name", "description", "connectors", "hydrodynamics"}:
        assert td[key] == original[key], key
    hydro, hydro0 = dict(td["hydrodynamics"]), dict(original["hydrodynamics"])
    if "hydrodynamics" not in own:
        assert hydro == hydro0
    else:
        refine, refine0 = hydro.pop("refine"), hydro0.pop("refine", [])
        heads, heads0 = hydro.pop("headings", [0.0]), hydro0.pop("headings", [0.0])
        assert set(heads0) <= set(heads)           # the original's headings, perhaps more
        assert hydro == hydro0
        assert refine[:len(refine0)] == refine0                   # the original's grid, plus
        finest = min(r["step"] for r in refine0) if refine0 else np.inf
        assert refine[len(refine0):] and all(r["step"] < finest for r in refine[len(refine0):])
    beams = with_overrides(original, own.get("set", {})).get("connectors", [])
    assert td["connectors"][:len(beams)] == beams      # appended: the beams keep their indices
    springs = td["connectors"][len(beams):]
    assert len(springs) == 2 and all(c["type"] == "spring" and "body_b" not in c
                                     for c in springs)   # to the earth
    assert [s["name"] for s in td["simulations"]] == [s["name"] for s in own["simulations"]]
    assert td["check"] == own["check"]


@pytest.mark.parametrize("name", ["catamaran_tow_timedomain", "twin_barges_beams_timedomain"])
def test_timedomain_grids_resolve_the_gap_resonances(name: str) -> None:
    """Steps <= 0.005 rad/s across the nearly trapped gap modes at 0.90-1.02 and 1.22-1.34 rad/s
    (damping peaks 0.01-0.04 rad/s wide), which check (c) needs (docs/timedomain.md)."""
    omega = np.sort(shipped_case(name).hydrodynamics.omega)
    for lo, hi in ((0.90, 1.02), (1.22, 1.34)):
        inside = omega[(omega >= lo - 1e-9) & (omega <= hi + 1e-9)]
        assert inside[0] == pytest.approx(lo) and inside[-1] == pytest.approx(hi)
        assert np.diff(inside).max() <= 0.005 + 1e-9


@pytest.mark.parametrize("name", ["catamaran_tow_timedomain", "twin_barges_beams_timedomain"])
def test_mooring_periods_are_at_least_100_s(name: str) -> None:
    case = shipped_case(name)
    for spec in case.stages.connectors:
        if spec.kind != "spring":
            continue
        body = case.body(spec.bodies[0])
        mass = 1025.0 * body.hull.closed_form_volume()
        rz = body.radii_of_gyration[2]
        for i, m_i in ((0, mass), (1, mass), (5, mass * rz**2)):
            period = 2 * np.pi * np.sqrt(m_i / spec.stiffness[i, i])
            assert period >= 99.5            # rigid-body mass alone; added mass lengthens it


def test_shipped_tables_parse() -> None:
    case = shipped_case("twin_barges_beams_timedomain")
    check = case.stages.check
    assert check.heading == pytest.approx(np.pi / 2)
    assert check.irregular.kind == "jonswap" and check.irregular.hs == 2.0
    sims = {s.name: s for s in case.stages.simulations}
    spread = sims["jonswap_quartering_spread_1h"].sea
    np.testing.assert_allclose(np.rad2deg(spread.spreading_headings), [90, 112.5, 135, 157.5, 180])
    assert sims["regular_beam_10s"].sea.period == 10.0


@pytest.mark.parametrize(("table", "key", "value", "match"), [
    ("simulations", "waves", "stokes", "waves"),
    ("simulations", "hs", -1.0, "hs"),
    ("simulations", "integrator", "rk4", "integrator"),
    ("simulations", "colour", "red", "colour"),
    ("check", "periods", [], "periods"),
    ("check", "phase_tolerance", 0.0, "phase_tolerance"),
])
def test_bad_entries_name_the_key(table: str, key: str, value, match: str) -> None:
    raw = tomllib.loads((CASES / "catamaran_tow_timedomain.toml").read_text())
    entry = raw[table][0] if table == "simulations" else raw[table]
    entry[key] = value
    with pytest.raises(CaseError, match=match) as info:
        case_from_dict(raw, path=CASES / "catamaran_tow_timedomain.toml")
    assert "catamaran_tow_timedomain.toml" in str(info.value)


def test_nonlinear_forces_table() -> None:
    # without the case's [[simulations]]: they are on the fast path, refused with nonlinear
    # forces when the case is read (tests/test_early_refusals.py)
    case = shipped_case("catamaran_tow_timedomain", simulations=None, nonlinear_forces=[
        {"name": "fender", "type": "contact", "body": "barge1", "point": [0.0, -20.5, 0.0],
         "body_b": "barge2", "point_b": [0.0, 20.5, 0.0], "normal": [0.0, 1.0, 0.0],
         "stiffness": 1e7, "damping": 1e5},
        {"name": "line", "type": "slack_line", "body": "barge1", "point": [45.0, -34.0, 2.0],
         "point_b": [345.0, -34.0, -300.0], "stiffness": 2e5, "length": 420.0}])
    fender, line = case.stages.nonlinear_forces
    assert fender.offset == pytest.approx(41.0)          # the gap along the normal
    assert line.offset == pytest.approx(np.hypot(300.0, 302.0) - 420.0)
    with pytest.raises(CaseError, match="normal"):
        shipped_case("catamaran_tow_timedomain", nonlinear_forces=[
            {"name": "f", "type": "contact", "body": "barge1", "point": [0, 0, 0],
             "stiffness": 1e7}])


@pytest.fixture
def fake_system(monkeypatch: pytest.MonkeyPatch):
    """The pipeline's coupled system replaced by the synthetic two-body system (no BEM, no
    fit); a simulation's key is then its own spec only."""
    from simcat.app import store
    from simcat.app.pipeline import Pipeline

    system = synthetic_system(headings_deg=(90.0,))
    monkeypatch.setattr(Pipeline, "system", lambda self, configuration=None: system)
    monkeypatch.setattr(Pipeline, "simulation_key",
                        lambda self, spec: store.artefact_key("simulation", spec=spec))
    return system




def _write_case(tmp_path, **changes) -> str:
    text = (CASES / "catamaran_tow_timedomain.toml").read_text()
    text = text.replace('name = "catamaran_tow_timedomain"', 'name = "small"')
    shutil.copy(CASES / "catamaran_tow.toml", tmp_path)     # the case it extends
    for old, new in changes.items():
        text = text.replace(old, new)
    path = tmp_path / "small.toml"
    path.write_text(text)
    return str(path)


def test_cli_simulate_and_check(fake_system, tmp_path, capsys) -> None:
    case = _write_case(tmp_path, **{
        "irregular_duration = 10800.0": "irregular_duration = 1500.0",
        "\nduration = 10800.0": "\nduration = 300.0",
        "duration = 3600.0": "duration = 300.0",
        "periods = [6.0, 8.0, 10.5, 13.0]": "periods = [8.0, 12.0]",
        "regular_duration = 1200.0": "regular_duration = 700.0"})
    out = tmp_path / "out"
    assert main(["--quiet", "simulate", case, "--out", str(out), "--only",
                 "regular_beam_10s"]) == 0
    with h5py.File(out / "results.h5", "r") as f:
        assert list(f["simulations"]) == ["regular_beam_10s"]
        assert f["simulations/regular_beam_10s/motion"].shape == (12001, 12)
    assert main(["--quiet", "simulate", case, "--out", str(out), "--only", "nope"]) == 1
    # a 15-min record scatters by up to ~12% in std here: beyond the 3-h tolerance of 5%,
    # and check says so with its exit status
    assert main(["--quiet", "check", case, "--out", str(out)]) == 1
    assert "FAILED" in (out / "check.md").read_text()
    capsys.readouterr()
    loose = _write_case(tmp_path, **{
        "irregular_duration = 10800.0": "irregular_duration = 1500.0\nstd_tolerance = 0.2",
        "periods = [6.0, 8.0, 10.5, 13.0]": "periods = [8.0, 12.0]",
        "regular_duration = 1200.0": "regular_duration = 700.0"})
    assert main(["--quiet", "check", loose, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "realisation (FD synthesis)" in text and "0 beyond tolerance" in text
    with h5py.File(out / "results.h5", "r") as f:
        assert f["check"].attrs["passed"]
        assert len(f["check/error"]) > 20
    assert "PASSED" in (out / "check.md").read_text()


def test_elevation_record_from_file(tmp_path) -> None:
    from simcat.waves import elevation

    t = np.arange(0.0, 60.0, 0.5)
    eta = 0.8 * np.sin(0.9 * t) + 0.2 * np.cos(2.1 * t + 0.3)
    np.savetxt(tmp_path / "eta.csv", np.c_[t, eta], delimiter=",")
    path = CASES / "catamaran_tow_timedomain.toml"
    raw = resolve_extends(tomllib.loads(path.read_text()), CASES, file=str(path))
    raw["simulations"] = [{"name": "rec", "waves": "elevation_record", "file": "eta.csv",
                           "heading": 90.0, "duration": 59.5, "dt": 0.5,
                           "allow_outside_band": True}]   # 2.1 rad/s lies above the BEM band
    case = case_from_dict(raw, path=tmp_path / "case.toml")
    sea = case.stages.simulations[0].sea.components(duration=59.5, dt=0.5)
    np.testing.assert_allclose(elevation(sea, t), eta, atol=1e-12)
    np.savetxt(tmp_path / "bad.csv", np.c_[np.r_[t[:-1], 70.0], eta], delimiter=",")
    raw["simulations"][0]["file"] = "bad.csv"
    with pytest.raises(CaseError, match="uniform"):
        case_from_dict(raw, path=tmp_path / "case.toml")


@pytest.mark.parametrize(("kind", "fields", "key"), [
    ("spectrum_table", {"spectrum_omega": np.array([0.5, 1.0])}, "spectrum_density"),
    ("spectrum_table", {"spectrum_density": np.array([1.0, 0.5])}, "spectrum_omega"),
    ("elevation_record", {"record_time": np.arange(4.0)}, "file"),
])
def test_a_sea_built_without_its_arrays_is_refused_by_key(kind, fields, key):
    # a SeaSpec made by hand (not from a case table) that lacks what its kind draws from
    sea = SeaSpec(kind=kind, heading=0.0, **fields)
    with pytest.raises(KeyedError, match=rf"^{key}: is required by a waves = '{kind}' sea$"):
        sea.components(duration=10.0, dt=0.5)


def test_a_spread_sea_without_its_headings_is_refused_by_key():
    sea = SeaSpec(kind="jonswap", heading=0.0, hs=2.0, tp=9.0, spreading=4.0)
    with pytest.raises(KeyedError, match=r"^spreading_headings: is required by a waves = 'jonswap' sea "
                                         r"with spreading$"):
        sea.attributes()

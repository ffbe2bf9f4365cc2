"""Refusals before any work (issue 24): a ``[[simulations]]`` entry the time domain cannot run
in a case with ``[[nonlinear_forces]]`` or ``[[moorings]]`` -- on the linear fast path, or
with probe records -- is refused when the case is read, naming the file, the simulation's key,
its value and the entry that forbids it; the command line stops there, before any BEM (the
injected solvers fail the test if the BEM starts)."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from composition_fixtures import pair_raw
from conftest import refusing_solvers

from simcat.app.loader import case_from_dict
from simcat.errors import CaseError

FORBIDS = {"contacts": "nonlinear_forces[0] 'fender'", "moorings": "moorings[0] 'a_fwd'"}
"""Feature -> the entry the message names as forbidding the fast path."""


def _raw(feature: str, **sim: object) -> dict:
    """The composition base with ``feature`` and a second simulation ``late`` (keys ``sim``);
    the first stays on the general path, so the refusal must name index 1."""
    raw = pair_raw(feature)
    late = {k: v for k, v in copy.deepcopy(raw["simulations"][0]).items() if k != "integrator"}
    raw["simulations"].append({**late, "name": "late", **sim})
    return raw


def _message(raw: dict, path: Path) -> str:
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=path)
    message = str(err.value)
    assert "\n" not in message, message
    return message


@pytest.mark.parametrize("feature", sorted(FORBIDS))
@pytest.mark.parametrize("integrator", [{}, {"integrator": "linear"}], ids=["default", "explicit"])
def test_the_fast_path_is_refused_on_load_naming_key_value_and_cause(feature, integrator, tmp_path) -> None:
    path = tmp_path / "case.toml"
    message = _message(_raw(feature, **integrator), path)
    assert message.startswith(f"{path}: simulations[1].integrator: simulation 'late' "), message
    assert FORBIDS[feature] in message and 'integrator = "general"' in message, message
    assert message.endswith("(got 'linear')"), message


@pytest.mark.parametrize("feature", sorted(FORBIDS))
def test_probe_records_are_refused_on_load_with_nonlinear_forces_or_moorings(feature, tmp_path) -> None:
    raw = _raw(feature, integrator="general", wave_probes=True)
    raw["wave_probes"] = [{"name": "p1", "position": [0.0, 0.0]}]
    path = tmp_path / "case.toml"
    message = _message(raw, path)
    assert message.startswith(f"{path}: simulations[1].wave_probes: simulation 'late': "), message
    assert FORBIDS[feature] in message and message.endswith("(got True)"), message


@pytest.mark.parametrize("feature", sorted(FORBIDS))
def test_the_general_path_loads(feature, tmp_path) -> None:
    """The refusal is of the fast path only: the same entry on the general path loads."""
    case = case_from_dict(_raw(feature, integrator="general"), path=tmp_path / "case.toml")
    assert [s.integrator for s in case.stages.simulations] == ["general", "general"]


def test_a_variant_on_the_fast_path_is_refused_naming_the_variant(tmp_path) -> None:
    """A variant's case is read as a whole case: one that sends the contacts' simulation down
    the fast path is refused on load too, under the variant's key."""
    raw = pair_raw("contacts")
    raw["variants"] = [{"name": "fast", "set": {"simulations[0].integrator": "linear"}}]
    path = tmp_path / "case.toml"
    message = _message(raw, path)
    assert message.startswith(f"{path}: variants[0].set: gives an invalid case: "), message
    assert "simulations[0].integrator" in message and "(got 'linear')" in message, message


CLI_CASE = """
name = "tethered"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 1.0
[hydrodynamics]
omega = {start = 0.3, stop = 3.0, num = 10}
headings = [90.0]
[[bodies]]
name = "box"
hull = {type = "box", length = 4.0, beam = 2.0, draft = 1.0}
position = [0.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
[[nonlinear_forces]]
name = "line"
type = "slack_line"
body = "box"
point = [2.0, 0.0, 0.0]
point_b = [30.0, 0.0, -20.0]
stiffness = 1.0e3
length = 40.0
[[simulations]]
name = "regular"
waves = "regular"
height = 1.0
period = 4.0
heading = 90.0
duration = 40.0
dt = 0.1
ramp = 10.0
"""


@pytest.mark.parametrize("command", ["run", "simulate"])
def test_the_command_line_stops_before_the_bem(command, tmp_path, capsys) -> None:
    """``simcat run`` / ``simcat simulate`` of such a case exit with the one-line refusal and
    never start the BEM or the fit (the injected solvers would fail the test)."""
    from simcat.app.cli import main

    path = tmp_path / "tethered.toml"
    path.write_text(CLI_CASE)
    solvers = refusing_solvers(fit=refusing_solvers("the fit started").solve_case)
    out = tmp_path / "out"
    assert main(["--quiet", command, str(path), "--out", str(out)], solvers=solvers) != 0
    err = capsys.readouterr().err
    assert f"{path}: simulations[0].integrator: simulation 'regular' " in err, err
    assert "nonlinear_forces[0] 'line'" in err and "(got 'linear')" in err, err
    assert not (out / "results.h5").exists()


def _swept(*features: str, limits: dict) -> dict:
    raw = pair_raw(*features, "sweeps")
    raw["sweeps"][0]["limits"] = limits
    return raw


@pytest.mark.parametrize("key", ["a.rol", "cat.roll", "fender.forc", "tie.fx", "tie.a.fq", "tye.a.fx"])
def test_a_limit_naming_no_output_is_refused_on_load(key, tmp_path) -> None:
    """A misspelt ``limits`` key was refused once the BEM and the fit were done: now when the
    case is read, naming the key, its value and the outputs."""
    path = tmp_path / "case.toml"
    message = _message(_swept("contacts", limits={"a.roll": 2.0, key: 3.0}), path)
    assert message.startswith(f"{path}: sweeps[0].limits.{key}: names no output of sweep 'ops'; "
                              "outputs: a.surge, "), message
    assert "b.yaw, fender.force; <connector>.<master node>.<fx..mz> of ['tie']" in message, message
    assert message.endswith("(got 3.0)"), message


@pytest.mark.parametrize("features", [("contacts",), ("hinge",)], ids="+".join)
def test_every_output_of_a_sweep_is_accepted_on_load(features, tmp_path) -> None:
    """The load-time outputs are the built model's: the DOF names of the configuration's bodies
    as the BEM names them (a group's hinge mode included) and every connector force of the
    static model; a case whose limits name each of them loads."""
    from simcat.app.preflight import sweep_outputs
    from simcat.connectors import build_connectors
    from simcat.hydro.bodies import configuration_bodies
    from simcat.hydro.reuse import dof_names_of
    from simcat.hydro.sanity import static_model

    case = case_from_dict(_swept(*features, limits={}), path=tmp_path / "case.toml")
    bodies = configuration_bodies(case, None)
    dofs, connectors, elements = sweep_outputs(case, 0)
    assert dofs == dof_names_of(bodies)
    assert ("hinge" in features) == ("cat.hinge" in dofs)
    forces = list(build_connectors(case.stages.connectors, static_model(case, bodies)).force_names) \
        if case.stages.connectors else []
    assert {f.split(".")[0] for f in forces} == set(connectors)
    outputs = [*dof_names_of(bodies), *forces, *(f"{e.name}.force" for e in case.stages.nonlinear_forces)]
    assert outputs[-1:] == (["fender.force"] if "contacts" in features else outputs[-1:])
    loaded = case_from_dict(_swept(*features, limits=dict.fromkeys(outputs, 1.0)), path=tmp_path / "case.toml")
    assert set(loaded.stages.sweeps[0].limits) == set(outputs)


@pytest.mark.parametrize(("change", "shown"), [
    ({"connectors[0].name": "tie2"}, "(['tie2'], ['fender']) than 'base' (['tie'], ['fender'])"),
    ({"nonlinear_forces[0].name": "pad"}, "(['tie'], ['pad']) than 'base' (['tie'], ['fender'])"),
])
def test_sweep_variants_with_other_outputs_are_refused_on_load(change, shown, tmp_path) -> None:
    """A sweep compares variants with the same connectors and elements: one that renames them
    was refused after the BEM and the fit, now when the case is read."""
    raw = pair_raw("contacts", "sweeps")
    raw["variants"] = [{"name": "other", "set": change}]
    raw["sweeps"][0]["variants"] = ["base", "other"]
    path = tmp_path / "case.toml"
    message = _message(raw, path)
    assert message.startswith(f"{path}: sweeps[0].variants: variant 'other' has other "), message
    assert shown in message and message.endswith("(got ['base', 'other'])"), message
    raw["variants"][0]["set"] = {"connectors[0].stiffness": [1e5, 1e5, 1e5, 0.0, 0.0, 0.0]}
    assert case_from_dict(raw, path=path).stages.sweeps[0].variants == ("base", "other")


def test_a_moored_drift_on_another_configuration_is_refused_naming_it(tmp_path) -> None:
    """The lines' statics and the moored RAOs a drift force needs are solved for the main
    configuration only: a moored simulation with a drift force on another configuration took
    the drift without the lines (on the composition pair: its mean drift 98-100 % of the largest
    off the main configuration's), so it is refused on load, naming the simulation's key and
    value; the same entry without a drift force, or on the main configuration, loads."""
    raw = _raw("moorings", integrator="general", drift_force="newman", configuration="again")
    raw["configurations"] = [{"name": "pair", "members": ["a", "b"]},
                             {"name": "again", "members": ["a", "b"]}]
    raw["hydrodynamics"]["mean_drift"] = True
    path = tmp_path / "case.toml"
    message = _message(raw, path)
    assert message.startswith(f"{path}: simulations[1].configuration: simulation 'late' "), message
    assert "drift_force = 'newman'" in message and "('pair')" in message, message
    assert FORBIDS["moorings"] in message and message.endswith("(got 'again')"), message
    for change in ({"drift_force": "none"}, {"configuration": "pair"}):
        ok = copy.deepcopy(raw)
        ok["simulations"][1].update(change)
        case_from_dict(ok, path=tmp_path / "ok.toml")

"""Features compose, an imported database's pairs (tests/test_composition.py holds the table):
``[hydrodynamics] source`` = WAMIT files of the composition case (simcat's export of its BEM
with the mean drift, its ``.7`` and ``.9``), without its ``.12d`` QTF (``imported``) or with
it and a simulation that uses it (``imported_qtf``), against every feature of
tests/composition_fixtures.py.

What the file cannot be is refused when the case is read, naming the key and
``hydrodynamics.source``: another configuration, a group, a gap lid, wave probes, simcat's own
drift or QTF, a group's hinge. The rest runs: the variants, the drift models, a fender, the
lines and the sweeps, each with its physics check. The runs make the WAMIT files once a
session (a BEM and an export, about 10 s a water depth): they are marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest
from composition_fixtures import FEATURES, modes_raw, pair_raw
from test_composition_timedomain import (
    FAST_FIT,
    HEIGHT,
    Memo,
    _regular,
    _same_runs,
    fd_run,
    simulator,
    sweep_against_simulation,
    without_fender,
)

from simcat.app.loader import case_from_dict
from simcat.errors import CaseError

IMPORTS = ("imported", "imported_qtf")


@pytest.fixture(scope="module")
def memo() -> Memo:
    return Memo()


@pytest.fixture(scope="module")
def simulate(memo, tmp_path_factory):
    return simulator(memo, tmp_path_factory.mktemp("composition_imported"))

REFUSED_WITH_SOURCE = {"configurations": ("configurations", ["pair", "single"]),
                       "group": ("groups[0].members", ["a", "b"]),
                       "gap_lid": ("mesh.gap_lid", True),
                       "probes": ("wave_probes", ["p1"]),
                       "mean_drift": ("hydrodynamics.mean_drift", True),
                       "qtf_own": ("hydrodynamics.qtf", {"strip": 0.5}),
                       "hinge": ("groups[0].modes", ["hinge"]),
                       "grading": ("mesh.grading", "cosine")}
"""feature -> (the key the message is about, the value shown); the message names
``hydrodynamics.source``."""


def imported_raw(*features: str) -> dict:
    raw = pair_raw(*features)
    raw["radiation"].update(FAST_FIT)
    return raw


MODES_VALUES = {"configurations": ["one", "two"], "group": ["cat", "spare"]}
"""The values the imported-modes case's snippets show where they differ (its one body ``cat``)."""


def raw_with(imported: str, feature: str | None = None, *, source=None) -> dict:
    """The pair's case: an imported database of the composition case (``imported``,
    ``imported_qtf``) or of its hinged group (``imported_modes``) with a feature."""
    if imported == "imported_modes":
        return modes_raw(feature, source=source)
    return pair_raw(imported, *([feature] if feature else []), source=source)


@pytest.mark.parametrize("imported", [*IMPORTS, "imported_modes"])
@pytest.mark.parametrize("feature", sorted(REFUSED_WITH_SOURCE))
def test_what_an_imported_database_cannot_be_is_refused_on_load(imported, feature, tmp_path) -> None:
    source = tmp_path / "src.1"
    source.write_text("")                 # never read: refused before
    key, value = REFUSED_WITH_SOURCE[feature]
    if imported == "imported_modes":
        value = MODES_VALUES.get(feature, value)
    with pytest.raises(CaseError) as err:
        case_from_dict(raw_with(imported, feature, source=source), path=tmp_path / "pair.toml")
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{tmp_path / 'pair.toml'}: {key}: "), message
    assert "hydrodynamics.source" in message.split(f": {key}: ", 1)[1], message
    assert message.endswith(f"(got {value!r})"), message


def test_the_refused_features_are_the_tables() -> None:
    assert set(REFUSED_WITH_SOURCE) | {"variants", "newman", "contacts", "moorings", "sweeps"} == set(FEATURES)


@pytest.mark.slow
@pytest.mark.parametrize("imported", IMPORTS)
def test_a_variant_on_an_imported_database(imported, memo, tmp_path) -> None:
    """imported x variants: the variant's RAOs on the imported database equal those of the
    case with its set applied directly, and move roll (5 % of critical on box a); the base's
    are the imported case's alone."""
    raw = imported_raw(imported, "variants")
    both, _, _ = fd_run(raw, memo, tmp_path / "both")
    direct_raw = imported_raw(imported)
    ((key, value),) = FEATURES["variants"]["variants"][0]["set"].items()
    direct_raw["bodies"][0]["extra_damping"] = value
    direct, _, _ = fd_run(direct_raw, memo, tmp_path / "direct")
    alone, _, _ = fd_run(imported_raw(imported), memo, tmp_path / "alone")
    variant, base = both.variants["damped"], both.raos["main"]
    np.testing.assert_allclose(variant.motion, direct.raos["main"].motion, rtol=1e-9,
                               atol=1e-12 * np.abs(variant.motion).max())
    np.testing.assert_allclose(base.motion, alone.raos["main"].motion, rtol=1e-9,
                               atol=1e-12 * np.abs(base.motion).max())
    roll = base.dof_names.index("a.roll")
    assert np.abs(variant.motion[..., roll] - base.motion[..., roll]).max() > \
        1e-3 * np.abs(base.motion[..., roll]).max()


@pytest.mark.slow
@pytest.mark.parametrize("imported", IMPORTS)
def test_the_drift_models_on_an_imported_database(imported, simulate, memo, tmp_path) -> None:
    """imported x newman (and the imported .12d beside it): in a regular beam sea Newman's
    force is (H/2)^2 times the imported mean drift table at its frequency (the file's ``.7``
    and ``.9`` as read), and the imported QTF's is (H/2)^2 times the real part of its
    diagonal there, every DOF, to 1e-6 of the largest (the file's periods are printed to 7
    digits: its grid frequency is 0.9 rad/s to ~1e-8 and the wave's force is interpolated
    there; measured 1e-8)."""
    raw = imported_raw(imported, "newman")
    raw["simulations"] = [_regular("reg", "newman")] + (
        [_regular("reg_qtf", "qtf")] if imported == "imported_qtf" else [])
    runs = simulate(raw)
    _, p, (b, w) = fd_run(raw, memo, tmp_path / "fd")
    db = p.database()
    expected = {"reg": (HEIGHT / 2) ** 2 * db.imported_mean_drift[b, w]}
    if imported == "imported_qtf":
        j = int(np.flatnonzero(np.isclose(db.qtf_omega, db.omega[w]))[0])
        h = int(np.flatnonzero(np.isclose(db.qtf_heading, db.heading[b]))[0])
        expected["reg_qtf"] = (HEIGHT / 2) ** 2 * db.qtf[h, j, j].real
    assert sorted(runs) == sorted(expected)
    for name, value in expected.items():
        assert np.abs(value[[1, 7]]).min() > 10.0        # the boxes' sway drift, some N
        np.testing.assert_allclose(runs[name]["mean_drift_force"], value, rtol=0,
                                   atol=1e-6 * np.abs(value).max(), err_msg=name)


@pytest.mark.slow
@pytest.mark.parametrize("imported", IMPORTS)
def test_a_fender_that_never_closes_on_an_imported_database(imported, simulate) -> None:
    """imported x contacts: the run equals the same case's without the fender, to round-off."""
    raw = imported_raw(imported, "contacts")
    _same_runs(simulate(raw), simulate(without_fender(raw)), f"{imported}+contacts")


@pytest.mark.slow
@pytest.mark.parametrize("imported", IMPORTS)
def test_the_lines_on_an_imported_database(imported, memo, tmp_path) -> None:
    """imported x moorings (the WAMIT files of the case at 60 m): the moored RAOs are the
    imported database's with the spring tie and the lines' linearised stiffness at their
    equilibrium and their dynamics beyond it, which moves sway."""
    from simcat.app.moorings import mooring_impedance, mooring_statics, with_mooring_stiffness
    from simcat.freqdomain import extra_damping, solve_rao

    raw = imported_raw(imported, "moorings")
    run, p, _ = fd_run(raw, memo, tmp_path / "fd")
    rao = run.raos["main"]
    db, conn = p.database(), p.connectors()
    assert db.water_depth == 60.0 and p.case.hydrodynamics.source is not None
    _, k_lines = mooring_statics(p)
    damping = extra_damping(p.case, db, conn)
    excess = mooring_impedance(p).impedance(db.omega, without=k_lines)     # the lines' dynamics
    moored = solve_rao(db, with_mooring_stiffness(conn, k_lines, tuple(db.dof_names)), extra_damping=damping,
                       extra_impedance=excess)
    free = solve_rao(db, conn, extra_damping=damping)
    np.testing.assert_allclose(rao.motion, moored.motion, rtol=1e-9, atol=1e-12 * np.abs(rao.motion).max())
    sway = [db.dof_names.index("a.sway"), db.dof_names.index("b.sway")]
    assert np.abs(rao.motion[..., sway] - free.motion[..., sway]).max() > \
        0.05 * np.abs(free.motion[..., sway]).max()


@pytest.mark.slow
@pytest.mark.parametrize("imported", IMPORTS)
def test_a_sweep_on_an_imported_database(imported, memo, tmp_path) -> None:
    """imported x sweeps: the sweep's one task has the statistics of its base simulation run
    by ``simcat simulate`` (for imported_qtf: the run with the imported QTF's drift force)."""
    raw = imported_raw(imported, "sweeps")
    if imported == "imported_qtf":
        raw["sweeps"][0]["simulation"] = "sea_12d"
    sweep_against_simulation(raw, memo, tmp_path, drift=imported == "imported_qtf", first="a.surge")


# -- imported generalised modes ------------------------------------------------------------------
def modes_case(feature: str | None = None) -> dict:
    raw = modes_raw(feature)
    raw["radiation"].update(FAST_FIT)
    return raw


@pytest.mark.slow
def test_a_variant_on_an_imported_database_with_modes(memo, tmp_path) -> None:
    """imported_modes x variants: the hinged group's database exported as WAMIT files (NEWMDS
    = 1) and imported with its [[bodies.modes]] gives the group's own RAOs, hinge included (to
    1e-4 of the largest: the files' printed digits; measured 1.5e-5); a variant (5 % of
    critical roll damping) on it equals its set applied directly and moves roll."""
    ref, _, _ = fd_run(imported_raw("hinge"), memo, tmp_path / "hinge")
    alone, _, _ = fd_run(modes_case(), memo, tmp_path / "alone")
    a, r = alone.raos["main"], ref.raos["main"]
    assert a.dof_names == r.dof_names == ("cat.surge", "cat.sway", "cat.heave", "cat.roll", "cat.pitch",
                                          "cat.yaw", "cat.hinge")
    np.testing.assert_allclose(a.motion, r.motion, rtol=0, atol=1e-4 * np.abs(r.motion).max())
    both, _, _ = fd_run(modes_case("variants"), memo, tmp_path / "both")
    direct_raw = modes_case()
    ((_, value),) = FEATURES["variants"]["variants"][0]["set"].items()
    direct_raw["bodies"][0]["extra_damping"] = value
    direct, _, _ = fd_run(direct_raw, memo, tmp_path / "direct")
    variant = both.variants["damped"]
    np.testing.assert_allclose(variant.motion, direct.raos["main"].motion, rtol=1e-9,
                               atol=1e-12 * np.abs(variant.motion).max())
    roll = a.dof_names.index("cat.roll")
    assert np.abs(variant.motion[..., roll] - a.motion[..., roll]).max() > 1e-3 * np.abs(a.motion[..., roll]).max()


@pytest.mark.slow
def test_newman_on_imported_modes_without_a_drift_file_is_refused_before_the_fit(memo, tmp_path) -> None:
    """imported_modes x newman: the hinged group has no mean drift (simcat's drift is built for
    rigid bodies), so its files have no .7/.8/.9: the simulation is refused once the database is
    read, before any fit, naming simulations[0].drift_force and the file."""
    from simcat.app.pipeline import Pipeline
    from simcat.app.solvers import Solvers

    def no_fit(*args, **kwargs):
        raise AssertionError("fitted before the drift was checked")

    raw = modes_case("newman")
    case = case_from_dict(raw, path=tmp_path / "pair.toml")
    with pytest.raises(CaseError) as err:
        Pipeline(case, tmp_path / "results.h5", solvers=Solvers(fit=no_fit)).simulate()
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'pair.toml'}: simulations[0].drift_force: "), message
    assert raw["hydrodynamics"]["source"] in message and ".7" in message, message


@pytest.mark.slow
def test_a_fender_that_never_closes_on_imported_modes(simulate) -> None:
    """imported_modes x contacts: a fender between the group's side and the earth, 50 m apart
    (the free group drifts some metres in sway), never closes: the run equals the same case's
    without it, to round-off, the fender's force zero throughout."""
    raw = modes_case("contacts")
    runs = simulate(raw)
    _same_runs(runs, simulate(without_fender(raw)), "imported_modes+contacts")
    assert np.all(runs["sea"]["element_force"] == 0.0)


@pytest.mark.slow
def test_the_lines_on_imported_modes(memo, tmp_path) -> None:
    """imported_modes x moorings (the hinged group's files at 60 m): the moored RAOs are the
    imported database's (hinge included) with the lines' linearised stiffness at equilibrium
    and their dynamics beyond it, which moves sway."""
    from simcat.app.moorings import mooring_impedance, mooring_statics, with_mooring_stiffness
    from simcat.freqdomain import extra_damping, solve_rao

    run, p, _ = fd_run(modes_case("moorings"), memo, tmp_path / "fd")
    rao = run.raos["main"]
    db, conn = p.database(), p.connectors()
    assert db.water_depth == 60.0 and "cat.hinge" in db.dof_names
    _, k_lines = mooring_statics(p)
    damping = extra_damping(p.case, db, conn)
    excess = mooring_impedance(p).impedance(db.omega, without=k_lines)     # the lines' dynamics
    moored = solve_rao(db, with_mooring_stiffness(conn, k_lines, tuple(db.dof_names)), extra_damping=damping,
                       extra_impedance=excess)
    free = solve_rao(db, conn, extra_damping=damping)
    np.testing.assert_allclose(rao.motion, moored.motion, rtol=1e-9, atol=1e-12 * np.abs(rao.motion).max())
    sway = db.dof_names.index("cat.sway")
    # the lines move sway: by 4.4 % of its peak with their dynamics (their dynamic stiffness is
    # below K_lin at these frequencies; K_lin alone moved it by more than 5 %)
    assert np.abs(rao.motion[..., sway] - free.motion[..., sway]).max() > \
        0.02 * np.abs(free.motion[..., sway]).max()


@pytest.mark.slow
def test_a_sweep_on_imported_modes(memo, tmp_path) -> None:
    """imported_modes x sweeps: the task has its base simulation's statistics, hinge included."""
    sweep_against_simulation(modes_case("sweeps"), memo, tmp_path, drift=False, first="cat.surge",
                             hinge=True)

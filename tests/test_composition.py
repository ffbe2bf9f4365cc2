"""Features compose (issue 24, item 5): every pair of the features of
tests/composition_fixtures.py either is refused when the case is read, in one line naming the
file, both keys and the value, or loads with each feature's table as it reads alone and reaches
the BEM without a refusal on the way; the pairs marked ``works`` also run (a real BEM of the
tiny base case, 8 frequencies, 4 m panels: about a second a configuration) and pass a physics
check of the combination. docs/composition.md holds the same table (checked here)."""

from __future__ import annotations

import copy
import itertools
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from composition_fixtures import FEATURES, IMPORTED, pair_raw
from conftest import ROOT, refusing_solvers
from test_composition_grading import GRADED
from test_composition_imported import REFUSED_WITH_SOURCE

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.errors import CaseError

_HINGE_SIM = ("simulations[0].drift_force", "groups[0].modes", "newman")
_CONTACT = ("nonlinear_forces[0].body", "groups[0].members", "a")
_LINE = ("moorings[0].body", "groups[0].members", "a")
_DAMPING = ("variants[0].set", "groups[0].members",
            {"fraction_of_critical": [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]})   # a member's damping

REFUSED: dict[tuple[str, str], tuple[str, str, object]] = {
    ("newman", "hinge"): _HINGE_SIM, ("qtf_own", "hinge"): ("hydrodynamics.qtf", "groups[0].modes", {"strip": 0.5}),
    ("group", "contacts"): _CONTACT, ("hinge", "contacts"): _CONTACT,
    ("group", "moorings"): _LINE, ("hinge", "moorings"): _LINE,
    ("group", "variants"): _DAMPING, ("variants", "hinge"): _DAMPING,
}
"""Pair -> (the key the message is about, the other key it names, the value shown)."""

_GROUP_IS_HULLS = ("the group solved with {} (direct method) has the rigid transform of its hulls "
                   "solved apart with it: A, B, F, M, C")
_PROBES_TOO = "; the probe's radiated elevation the hulls' combined, the diffracted the same"
_HINGE_TOO = "; the hinge mode is the hulls' antisymmetric roll about the hinge axis"
_GROUP_CONFIGURATION = ("a configuration `cat` of the group, derived from the pair's BEM without a solve, "
                        "has the database and RAOs of the group solved alone")

_LINES = ("the moored RAOs are the {} database's with the spring tie and the lines' K_lin at "
          "equilibrium and their dynamics, which moves sway; the probe elevation the diffracted wave "
          "plus the wave radiated by the moored motions")
_UNSEEN = "the simulations equal those of `{}` alone, record by record ({})"
_VARIANT = "a variant acts in the frequency domain and in sweeps, not in `[[simulations]]`"
_FENDER = ("the fender never closes its 6 m gap: the run equals the same case's without it on the "
           "general path, zero force, no impact")
_FENDER_MOORED = ("the fender never closes its 6 m gap: the run (on the events path, the lines beside "
                  "the contacts) equals the same case's without it (ETDRK4) to 1e-6 (measured "
                  "1.9e-7 at dt = 0.2 s, ETDRK4's fourth order on the lines' force), zero force, "
                  "no impact")
_GROUP_DRIFT = ("in a regular wave {} drift force is (H/2)^2 x the group's frequency-domain {} on its "
                "six DOFs")
_SWEPT = "the sweep's one task has the mean and std of its base simulation run by `simcat simulate`"

WORKS: dict[tuple[str, str], str] = {
    ("configurations", "mean_drift"): "the main configuration's mean drift equals the drift "
    "without the second configuration; the second's (box a alone) has its six DOFs, finite",
    ("variants", "mean_drift"): "the base's mean drift equals the drift without the variant; the "
    "variant's drift and motions equal those of the case with the variant's set applied directly",
    ("variants", "probes"): "the base's probe elevations equal those without the variant; the "
    "variant's elevations and motions equal those of the case with the variant's set applied directly",
    ("variants", "gap_lid"): "the base's motions equal those without the variant; the variant's "
    "equal those of the case with the variant's set applied directly",
    ("variants", "moorings"): "the base's motions (the lines' stiffness in K) equal those without "
    "the variant; the variant's equal those of the case with the variant's set applied directly",
    ("configurations", "gap_lid"): "the main configuration's motions equal those without the second "
    "configuration; the second (no gap, no lid) has its six DOFs, finite",
    ("configurations", "variants"): "the variant's motions on the main configuration equal those "
    "without the second configuration, as do the base's",
    ("configurations", "moorings"): "the main configuration's motions (with the lines' stiffness) "
    "equal those without the second configuration; the second has its six DOFs, finite; a moored "
    "simulation with a drift force on the second is refused on load (tests/test_early_refusals.py)",
    # tests/test_composition_bem.py: a group's database is the transform of its hulls'
    ("group", "gap_lid"): _GROUP_IS_HULLS.format("the lid"),
    ("group", "probes"): _GROUP_IS_HULLS.format("the probes") + _PROBES_TOO,
    ("gap_lid", "hinge"): _GROUP_IS_HULLS.format("the lid") + _HINGE_TOO,
    ("probes", "hinge"): _GROUP_IS_HULLS.format("the probes") + _PROBES_TOO + _HINGE_TOO,
    ("configurations", "group"): _GROUP_CONFIGURATION,
    ("configurations", "hinge"): _GROUP_CONFIGURATION + " (hinge mode included)",
    ("group", "mean_drift"): "the group's near-field drift operator (all six rows) is its hulls' "
    "summed, each hull's DOFs about the group's reference point",
    ("gap_lid", "moorings"): _LINES.format("lid"),
    ("probes", "moorings"): _LINES.format("probes'"),
    # tests/test_composition_timedomain.py
    ("configurations", "newman"): _UNSEEN.format("newman", "a second configuration has its own database"),
    ("configurations", "qtf_own"): _UNSEEN.format("qtf_own", "a second configuration has its own database"),
    ("configurations", "contacts"): _UNSEEN.format("contacts", "a second configuration has its own database"),
    ("variants", "newman"): _UNSEEN.format("newman", _VARIANT),
    ("variants", "qtf_own"): _UNSEEN.format("qtf_own", _VARIANT),
    ("variants", "contacts"): _UNSEEN.format("contacts", _VARIANT),
    ("mean_drift", "contacts"): _UNSEEN.format("contacts", "without a `drift_force` the mean drift is "
                                               "a frequency-domain output"),
    ("gap_lid", "contacts"): _FENDER, ("probes", "contacts"): _FENDER, ("newman", "contacts"): _FENDER,
    ("qtf_own", "contacts"): _FENDER, ("contacts", "moorings"): _FENDER_MOORED,
    ("group", "newman"): _GROUP_DRIFT.format("Newman's", "design drift"),
    ("group", "qtf_own"): _GROUP_DRIFT.format("the QTF's", "mean drift (`rao/mean_drift`, the QTF's diagonal)"),
    ("newman", "qtf_own"): "each of the two simulations equals its feature's alone; in a regular wave "
    "both forces are (H/2)^2 x the design drift (the own QTF's diagonal is made `rao/mean_drift`)",
    ("qtf_own", "moorings"): "in a regular wave the moored run's QTF drift force is (H/2)^2 x the mean "
    "drift of the moored RAOs (the lines' K_lin and dynamics), every DOF (it took the unmoored RAOs before)",
    **{(a, "sweeps"): _SWEPT for a in ("configurations", "group", "gap_lid", "probes", "mean_drift",
                                       "hinge")},
    ("qtf_own", "sweeps"): _SWEPT + " (the base: the QTF's run; its drift force acts in the task)",
    # grading: the checks above on the graded meshes
    ("configurations", "grading"): "the main configuration's motions on the graded meshes equal those "
    "without the second configuration; the second (box a alone) has its six DOFs, finite",
    ("variants", "grading"): "the base's motions on the graded meshes equal those without the variant; "
    "the variant's equal those of the case with the variant's set applied directly",
    ("contacts", "grading"): _FENDER, ("sweeps", "grading"): _SWEPT,
}
"""Pairs that run and pass a physics check here (``test_*_compose*``) or in
tests/test_composition_bem.py and tests/test_composition_timedomain.py, on the same case."""

_REGULAR = "tests/test_drift_compose.py::test_the_slow_drift_in_a_regular_wave_is_the_lid_or_probe_cases_drift"

ELSEWHERE: dict[tuple[str, str], tuple[str, str]] = {
    ("mean_drift", "moorings"): ("tests/test_composition_timedomain.py::test_a_moored_runs_drift_is_"
                                 "that_of_the_moored_motions", "the moored case's frequency-domain "
                                 "mean drift is that of the moored RAOs (the lines' K_lin and dynamics): a moored "
                                 "run's regular-wave drift force is (H/2)^2 times it, and it differs "
                                 "from the unmoored RAOs' by more than 2 % in sway or heave"),
    ("moorings", "sweeps"): ("tests/test_moorings_sweep.py::test_moored_sweep_tasks_are_the_runs_"
                             "made_directly", "each task runs MoorDyn's lines afresh and equals the "
                             "same run made directly; its mean offset is the moored equilibrium; "
                             "with a drift force the task's drift is the direct run's, of the "
                             "moored RAOs, and a variant's that of its own moored RAOs (both in "
                             "tests/test_composition_timedomain.py)"),
    ("newman", "moorings"): ("tests/test_moorings_statics.py::test_run_under_a_mean_force_starts_at_"
                             "its_equilibrium", "the run starts at the lines' equilibrium under its "
                             "mean drift and stays there (a given mean force, ramped in as the drift)"),
    ("newman", "sweeps"): ("tests/test_simulation_recipe.py::test_a_sweep_task_carries_the_newman_"
                           "drift_of_its_base_simulation", "a task's mean offset is its base "
                           "simulation's, Newman's drift included"),
    ("contacts", "sweeps"): ("tests/test_sweeps.py::test_contacts_in_a_sweep_count_impacts_and_time_"
                             "in_contact", "a task's impacts, time in contact and peak force are "
                             "those of the same run made directly"),
    ("variants", "sweeps"): ("tests/test_sweeps.py::test_variants_build_their_own_model",
                             "each variant's task runs the variant's own system"),
    ("gap_lid", "probes"): ("tests/test_gap_lid_case.py::test_probe_elevation_is_capytaines_at_eps_"
                            "zero", "at eps = 0 the probes' elevation is Capytaine's free surface"),
    ("configurations", "probes"): ("tests/test_gap_lid_case.py::test_probes_without_a_lid",
                                   "every configuration's database with probes equals Capytaine's"),
    ("gap_lid", "mean_drift"): ("tests/test_drift_compose.py::test_control_surfaces_and_far_field_"
                                "balance_with_a_dissipative_lid", "the two boxes' control surfaces "
                                "balance the far field with the lid's force (the same file: at eps = 0 "
                                "the drift without a lid, mirror symmetry, the lid's force in long waves)"),
    ("gap_lid", "newman"): (_REGULAR,
                            "a regular wave's mean Newman force is A^2 times rao/mean_drift"),
    ("gap_lid", "qtf_own"): (_REGULAR,
                             "a regular wave's mean QTF force is A^2 times the QTF's diagonal, `rao/mean_drift`"),
    ("probes", "newman"): (_REGULAR,
                           "a regular wave's mean Newman force is A^2 times rao/mean_drift"),
    ("probes", "qtf_own"): (_REGULAR,
                            "a regular wave's mean QTF force is A^2 times the QTF's diagonal, `rao/mean_drift`"),
    ("mean_drift", "hinge"): ("tests/test_drift_modes.py::test_the_hinge_modes_drift_is_the_hinged_pairs",
                              "the group's surge, sway and yaw drift equal the two boxes' tied by the "
                              "hinge connector (a stiff hinge: the rigid group's, all six)"),
    ("probes", "mean_drift"): ("tests/test_drift_compose.py::test_wave_probes_do_not_change_the_drift",
                               "the drift with probes is the drift without them (bit for bit with a "
                               "lid, to round-off alone)"),
    ("newman", "grading"): (_REGULAR, "a regular wave's mean Newman force on the graded meshes is "
                            "A^2 times rao/mean_drift"),
    ("qtf_own", "grading"): (_REGULAR, "a regular wave's mean QTF force on the graded meshes is A^2 "
                             "times the QTF's diagonal, `rao/mean_drift`"),
    **{pair: (f"tests/test_composition_grading.py::{test}", what) for pair, (test, what) in GRADED.items()},
}
"""Pairs that run and pass a physics check in another test file, on another case: (test, what
it checks)."""

SAME = {("mean_drift", "newman"): ("newman", "it sets `mean_drift = true`"),
        ("mean_drift", "qtf_own"): ("qtf_own", "it sets `mean_drift = true`"),
        ("group", "hinge"): ("hinge", "its group `cat` is the group with a hinge"),
        ("imported", "imported_qtf"): ("imported_qtf", "the same files with the `.12d` beside them")}
"""Pairs whose case is one feature's alone: (that feature, why)."""

OPEN = "loads, each table as alone, reaches the BEM; no physics check yet"

FEATURE_PAIRS = list(itertools.combinations(FEATURES, 2))
IMPORT_KINDS = (*IMPORTED, "imported_modes")
"""The imported databases: the composition case's WAMIT files (without and with the ``.12d``)
and its hinged group's (a generalised mode, ``[[bodies.modes]]``)."""
IMPORTED_PAIRS = [(i, f) for i in IMPORT_KINDS for f in FEATURES] + [("imported", "imported_qtf")]
"""An imported database (tests/test_composition_imported.py) against every feature."""
PAIRS = FEATURE_PAIRS + IMPORTED_PAIRS

_IMPORTED_VARIANT = ("the variant's RAOs on the imported database equal those of its set applied "
                     "directly and move roll; the base's are the imported case's alone")
_IMPORTED_LINES = ("the moored RAOs are the imported database's (the files at 60 m) with the spring "
                   "tie and the lines' K_lin at equilibrium and their dynamics, which moves sway")
IMPORTED_WORKS: dict[tuple[str, str], str] = {
    ("imported", "variants"): _IMPORTED_VARIANT, ("imported_qtf", "variants"): _IMPORTED_VARIANT,
    ("imported", "newman"): "in a regular wave Newman's force is (H/2)^2 x the file's mean drift "
    "table (its .7/.9 as read), every DOF",
    ("imported_qtf", "newman"): "in a regular wave Newman's force is (H/2)^2 x the file's mean drift "
    "table, the imported QTF's (H/2)^2 x the real part of the .12d's diagonal, every DOF",
    ("imported", "contacts"): _FENDER, ("imported_qtf", "contacts"): _FENDER,
    ("imported", "moorings"): _IMPORTED_LINES, ("imported_qtf", "moorings"): _IMPORTED_LINES,
    ("imported", "sweeps"): _SWEPT,
    ("imported_qtf", "sweeps"): _SWEPT + " (the base: the imported QTF's run)",
    ("imported_modes", "variants"): "the hinged group's files imported with `[[bodies.modes]]` give the "
    "group's own RAOs, hinge included (to the files' digits); the variant's equal its set applied "
    "directly and move roll",
    ("imported_modes", "newman"): "refused when its database is read, before any fit: "
    "`simulations[0].drift_force` / the source file (no `.7`/`.8`/`.9`: a hinged group has no mean drift)",
    ("imported_modes", "contacts"): "a fender from the group to the earth 50 m off never closes: the run "
    "equals the same case's without it, zero force",
    ("imported_modes", "moorings"): "the moored RAOs (hinge included) are the imported database's (the "
    "files at 60 m) with the lines' K_lin at equilibrium and their dynamics, which moves sway",
    ("imported_modes", "sweeps"): _SWEPT + " (hinge included)",
}
"""Imported pairs that run and pass a physics check in tests/test_composition_imported.py."""


def outcome(pair: tuple[str, str]) -> str:
    """The table's outcome of a pair: ``refused: key / key``, ``works: ...`` or ``open: ...``."""
    if pair in REFUSED:
        key, other, _ = REFUSED[pair]
        return f"refused: `{key}` / `{other}`"
    if pair in IMPORTED_WORKS and IMPORTED_WORKS[pair].startswith("refused"):
        return IMPORTED_WORKS[pair]
    if pair[0] in IMPORT_KINDS and pair[1] in REFUSED_WITH_SOURCE:
        return f"refused: `{REFUSED_WITH_SOURCE[pair[1]][0]}` / `hydrodynamics.source`"
    if pair in IMPORTED_WORKS:
        return f"works: {IMPORTED_WORKS[pair]}"
    if pair in WORKS:
        return f"works: {WORKS[pair]}"
    if pair in SAME:
        feature, why = SAME[pair]
        return f"works: the case is `{feature}` alone ({why})"
    if pair in ELSEWHERE:
        test, what = ELSEWHERE[pair]
        return f"works: {what} (`{test}`)"
    return f"open: {OPEN}"


def _load(tmp_path: Path, *features: str):
    return case_from_dict(pair_raw(*features), path=tmp_path / "pair.toml")


def test_the_table_holds_known_pairs_only() -> None:
    assert set(REFUSED) <= set(PAIRS) and set(WORKS) <= set(PAIRS) and set(ELSEWHERE) <= set(PAIRS)
    assert set(IMPORTED_WORKS) <= set(IMPORTED_PAIRS)
    assert not [p for p in IMPORTED_PAIRS if outcome(p).startswith("open")]     # none left open
    assert not [p for p in PAIRS if outcome(p).startswith("open")]              # nor among the features
    assert not set(REFUSED) & set(WORKS) and not set(REFUSED) & set(ELSEWHERE)
    assert not set(WORKS) & set(ELSEWHERE)
    assert len({*REFUSED, *WORKS, *ELSEWHERE, *SAME}) == len(REFUSED) + len(WORKS) + len(ELSEWHERE) + len(SAME)


@pytest.mark.parametrize("pair", sorted(SAME), ids="+".join)
def test_a_pair_that_is_one_feature_alone(pair) -> None:
    stub = Path("src.1")        # an imported database's file: not made, not read
    assert pair_raw(*pair, source=stub) == pair_raw(SAME[pair][0], source=stub)


@pytest.mark.parametrize("pair", sorted(ELSEWHERE), ids="+".join)
def test_the_checks_done_elsewhere_exist(pair) -> None:
    path, name = ELSEWHERE[pair][0].split("::")
    assert re.search(rf"^def {name}\(", (ROOT / path).read_text(), flags=re.M), ELSEWHERE[pair][0]


@pytest.mark.parametrize("pair", sorted(REFUSED), ids="+".join)
def test_pair_is_refused_on_load_naming_both_keys(pair, tmp_path) -> None:
    key, other, value = REFUSED[pair]
    with pytest.raises(CaseError) as err:
        _load(tmp_path, *pair)
    message = str(err.value)
    assert "\n" not in message, message
    assert message.startswith(f"{tmp_path / 'pair.toml'}: {key}: "), message
    assert other in message.split(f": {key}: ", 1)[1], message
    assert message.endswith(f"(got {value!r})"), message


def test_a_members_damping_is_refused_unless_it_floats_alone_somewhere(tmp_path) -> None:
    """A group member's extra_damping was dropped without a word (the group's acts): refused,
    naming it and the group's members; a body that is a configuration's own body keeps it."""
    damping = {"fraction_of_critical": [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]}
    raw = pair_raw("group")
    raw["bodies"][1]["extra_damping"] = damping
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=tmp_path / "pair.toml")
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{tmp_path / 'pair.toml'}: bodies[1].extra_damping: ")
    assert "groups[0].members" in message and message.endswith(f"(got {damping!r})"), message
    raw["configurations"] = [{"name": "cat", "members": ["cat"]}, {"name": "b", "members": ["b"]}]
    case = case_from_dict(raw, path=tmp_path / "pair.toml")
    assert case.bodies[1].extra_damping["fraction_of_critical"][3] == 0.05


def test_a_contact_off_the_main_configuration_is_refused(tmp_path) -> None:
    """The time domain runs the main configuration: a contact on a body it leaves out is
    refused on load, naming the contact's key and configurations[0].members."""
    raw = pair_raw("configurations", "contacts")
    raw["configurations"].reverse()                    # main: box a alone
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=tmp_path / "pair.toml")
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'pair.toml'}: nonlinear_forces[0].body_b: "), message
    assert "configurations[0].members ['a']" in message and message.endswith("(got 'b')"), message


def _declared(case, feature: str) -> object:
    """What a feature's snippet declares, as the loaded case holds it."""
    s, h = case.stages, case.hydrodynamics
    drift = {x.name: x.drift_force for x in s.simulations}
    return {
        "configurations": lambda: [(c.name, c.members) for c in case.configurations],
        "group": lambda: [(g.name, g.members) for g in case.groups],
        "variants": lambda: [(v.name, repr(v.case.bodies)) for v in s.variants],
        "gap_lid": lambda: repr(case.mesh.gap_lid),
        "probes": lambda: repr(case.wave_probes),
        "mean_drift": lambda: h.mean_drift,
        "newman": lambda: (h.mean_drift, drift["sea"]),
        "qtf_own": lambda: (h.qtf_strip, drift["sea_qtf"]),
        "hinge": lambda: repr(case.groups),
        "contacts": lambda: (repr(s.nonlinear_forces), [x.integrator for x in s.simulations if x.name == "sea"]),
        "moorings": lambda: (repr(s.moorings), case.environment.water_depth),
        "sweeps": lambda: [(w.name, len(w.tasks())) for w in s.sweeps],
        "grading": lambda: case.mesh.grading,
    }[feature]()


@pytest.mark.parametrize("pair", [p for p in FEATURE_PAIRS if p not in REFUSED], ids="+".join)
def test_pair_loads_and_reaches_the_bem(pair, tmp_path) -> None:
    """Each feature reads in the pair as it reads alone (a merge that dropped or changed a
    table fails), and the pipeline's preflight lets the pair through to the BEM (a refusing
    solver stands in for it: a late refusal or a crash before it fails)."""
    both = _load(tmp_path, *pair)
    for feature in pair:
        alone = _load(tmp_path, feature)
        if {"configurations", "gap_lid"} == set(pair) and feature == "configurations":
            # the lid's eps sweep adds its configurations after each one with a gap
            assert [c.name for c in both.configurations if c.base is None] == ["pair", "single"]
            continue
        if feature in ("configurations", "group", "hinge") and set(pair) & {"gap_lid"}:
            continue    # the lid's configurations: checked by test_gap_lid_case.py
        if feature == "configurations" and set(pair) & {"group", "hinge"}:
            # a configuration of the group is added after the two of the snippet
            assert _declared(both, feature)[:2] == _declared(alone, feature), feature
            continue
        assert _declared(both, feature) == _declared(alone, feature), feature
    results = tmp_path / "results" / "results.h5"
    with pytest.raises(AssertionError, match="the BEM started"):
        Pipeline(both, results, solvers=refusing_solvers()).database()


def test_docs_table_lists_the_same_pairs_and_outcomes() -> None:
    text = (ROOT / "docs" / "composition.md").read_text()
    rows = re.findall(r"^\| `([a-z_]+)` \| `([a-z_]+)` \| (.+?) \|$", text, flags=re.M)
    docs = {(a, b): out for a, b, out in rows}
    assert len(rows) == len(docs) == len(PAIRS)
    assert docs == {p: outcome(p) for p in PAIRS}


# -- the pairs that run ---------------------------------------------------------------------
QUANTITY = {"mean_drift": "mean_drift", "probes": "wave_elevation", "gap_lid": "motion",
            "moorings": "motion", "grading": "motion"}
"""The output a feature adds to the RAOs."""

_TIGHT = dict(rtol=1e-9, atol=0.0)
"""The same BEM database (stored once, reused) and the same linear solve: equal to rounding."""


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """feature -> a results file holding the BEM of the base case with that feature (solved
    once; a pair copies it, so its pipeline reuses the database: the BEM inputs are the same)."""
    root = tmp_path_factory.mktemp("composition")
    out: dict[str, Path] = {}

    def get(feature: str) -> Path:
        if feature not in out:
            folder = root / feature
            folder.mkdir()
            case = _load(folder, feature)
            Pipeline(case, folder / "results.h5").database()
            out[feature] = folder / "results.h5"
        return out[feature]
    return get


def _raos(stored, feature: str, raw: dict, folder: Path):
    folder.mkdir()
    shutil.copy(stored(feature), folder / "results.h5")
    p = Pipeline(case_from_dict(raw, path=folder / "pair.toml"), folder / "results.h5",
                 solvers=refusing_solvers("the BEM ran again: the stored database was not reused"))
    return p.raos()


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, what
    np.testing.assert_allclose(a, b, rtol=_TIGHT["rtol"], atol=1e-9 * np.abs(b).max(), err_msg=what)


@pytest.mark.parametrize("feature", ["mean_drift", "probes", "gap_lid", "moorings", "grading"])
def test_variants_compose(feature, stored, tmp_path) -> None:
    """Variants x a feature of the RAOs: the base's output equals the feature's alone; the
    variant's output equals the case with the variant's ``set`` applied directly (the variant
    changes only the roll damping of body a, so it must move the roll motion)."""
    q = QUANTITY[feature]
    alone = _raos(stored, feature, pair_raw(feature), tmp_path / "alone")
    both = _raos(stored, feature, pair_raw("variants", feature), tmp_path / "both")
    direct_raw = pair_raw(feature)
    ((key, value),) = FEATURES["variants"]["variants"][0]["set"].items()
    assert key == "bodies[0].extra_damping"
    direct_raw["bodies"][0]["extra_damping"] = copy.deepcopy(value)
    direct = _raos(stored, feature, direct_raw, tmp_path / "direct")
    base, variant, ref = both.raos["main"], both.variants["damped"], direct.raos["main"]
    assert getattr(alone.raos["main"], q) is not None and getattr(variant, q) is not None, q
    _close(getattr(base, q), getattr(alone.raos["main"], q), f"base {q}")
    _close(getattr(variant, q), getattr(ref, q), f"variant {q}")
    _close(variant.motion, ref.motion, "variant motion")
    roll = base.dof_names.index("a.roll")
    assert np.abs(variant.motion[..., roll] - base.motion[..., roll]).max() > \
        1e-3 * np.abs(base.motion[..., roll]).max()


@pytest.mark.parametrize("feature", ["mean_drift", "gap_lid", "moorings", "grading"])
def test_configurations_compose(feature, stored, tmp_path) -> None:
    """A second configuration leaves the main one's output as it is alone (the same bodies:
    the same BEM; the lid, the moorings and the connectors act on it as alone); the second
    (box a alone, free floating, no gap so no lid) has its own six DOFs, finite."""
    q = QUANTITY[feature]
    alone = _raos(stored, feature, pair_raw(feature), tmp_path / "alone")
    folder = tmp_path / "both"
    folder.mkdir()
    both = Pipeline(_load(folder, "configurations", feature), folder / "results.h5").raos()
    _close(getattr(both.raos["pair"], q), getattr(alone.raos["main"], q), f"main configuration {q}")
    single = both.raos["single"]
    assert single.dof_names == ("a.surge", "a.sway", "a.heave", "a.roll", "a.pitch", "a.yaw")
    assert np.isfinite(getattr(single, q)).all() and np.abs(getattr(single, q)).max() > 0


def test_configurations_compose_with_variants(stored, tmp_path) -> None:
    """A variant acts on the main configuration: its RAOs there equal the variant's without the
    second configuration, and the second configuration's are the free box a's either way."""
    alone = _raos(stored, "variants", pair_raw("variants"), tmp_path / "alone")
    folder = tmp_path / "both"
    folder.mkdir()
    both = Pipeline(_load(folder, "configurations", "variants"), folder / "results.h5").raos()
    _close(both.variants["damped"].motion, alone.variants["damped"].motion, "variant motion")
    _close(both.raos["pair"].motion, alone.raos["main"].motion, "base motion")
    assert np.isfinite(both.raos["single"].motion).all()


def test_the_works_rows_name_the_pairs_the_composition_modules_check() -> None:
    """The pairs tests/test_composition_bem.py and tests/test_composition_timedomain.py check
    are rows of the table that say so (a check not in the table, or in two modules, fails)."""
    from test_composition_timedomain import OPEN_FENDER, SWEPT, UNSEEN

    def pair(a: str, b: str) -> tuple[str, str]:
        order = list(FEATURES)
        return (a, b) if order.index(a) < order.index(b) else (b, a)

    td = {*UNSEEN, *(pair(f, "contacts") for f in OPEN_FENDER), *(pair(f, "sweeps") for f in SWEPT),
          ("group", "newman"), ("group", "qtf_own"), ("newman", "qtf_own"), ("qtf_own", "moorings")}
    bem = {pair(g, f) for g in ("group", "hinge") for f in ("gap_lid", "probes")} | {
        ("configurations", "group"), ("configurations", "hinge"), ("group", "mean_drift"),
        ("gap_lid", "moorings"), ("probes", "moorings")}
    assert td | bem <= set(WORKS) and not td & bem     # (other rows: their own checks)

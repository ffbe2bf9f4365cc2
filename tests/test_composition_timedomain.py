"""Features compose, the time domain's pairs (tests/test_composition.py holds the table): the
simulations and sweeps of the tiny composition case with a second configuration, a variant,
a group, the gap lid, the probes, the drift models, a fender and mooring lines.

Every case runs through :class:`simcat.app.pipeline.Pipeline` as ``simcat simulate`` and
``simcat sweep`` run it. Its solvers remember the BEM by its input key
(:func:`simcat.hydro.bem.bem_input_hash`, as a stored database is reused) and the radiation fit
by its inputs (the database's omega, A, B, A_inf, the system matrices and ``[radiation]``), so
the cases of a pair share them; the fit is coarse (``FAST_FIT``: the comparisons hold any
model, the same on both sides). The simulations are 100-s JONSWAP records at dt = 0.2 s (the
regular waves of the drift checks 60 s at 0.1 s; the moored runs shorter). Two runs of the same
system, sea and integrator are compared to 1e-12 of each record's largest value (round-off:
the general path's element sums differ in the last bits, measured 5e-14).
"""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path

import h5py
import numpy as np
import pytest
from composition_fixtures import pair_raw

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.app.solvers import DEFAULT_SOLVERS, Solvers
from simcat.app.store import digest
from simcat.hydro.bem import bem_input_hash
from simcat.hydro.bodies import with_body_matrices

FAST_FIT = {"accuracy": 0.1, "max_order": 8, "passivity_points": 300}
"""A coarse radiation fit (2 s instead of 6 s here); both sides of a comparison share it."""

def default_and_slow(values, default, ids=None):
    """``values`` as parameters, those outside ``default`` marked slow (the default suite runs
    one or more of each kind; ``-m slow`` the rest)."""
    return [v if v in default else pytest.param(v, marks=pytest.mark.slow, id=ids(v) if ids else None)
            for v in values]


class Memo:
    """The BEM and the fit, each computed once for the same inputs (counted)."""

    def __init__(self) -> None:
        self.bem: dict[object, object] = {}
        self.fits: dict[str, object] = {}
        self.solved = 0
        self.fitted = 0

    def solve_case(self, case, configuration, *, progress=False):
        key = bem_input_hash(case, configuration)
        if key not in self.bem:
            self.solved += 1
            self.bem[key] = DEFAULT_SOLVERS.solve_case(case, configuration, progress=progress)
        return with_body_matrices(case, self.bem[key], configuration)

    def solve_sweep(self, case, configurations, *, progress=False):
        key = tuple(bem_input_hash(case, c) for c in configurations)
        if key not in self.bem:
            self.solved += 1
            self.bem[key] = DEFAULT_SOLVERS.solve_sweep(case, configurations, progress=progress)
        return {name: with_body_matrices(case, db, name) for name, db in self.bem[key].items()}

    def fit(self, db, *, spec, system):
        key = hashlib.sha256("|".join([
            digest(db.omega, db.added_mass, db.radiation_damping,
                   db.added_mass_inf if db.added_mass_inf is not None else 0.0, *system),
            repr(db.dof_names), repr(spec)]).encode()).hexdigest()
        if key not in self.fits:
            self.fitted += 1
            self.fits[key] = DEFAULT_SOLVERS.fit(db, spec=spec, system=system)
        return self.fits[key]

    def solvers(self) -> Solvers:
        return Solvers(solve_case=self.solve_case, solve_sweep=self.solve_sweep, fit=self.fit)


def raw_of(*features: str) -> dict:
    """The pair's case, with the coarse fit."""
    raw = pair_raw(*features)
    raw["radiation"].update(FAST_FIT)
    return raw


def without_fender(raw: dict) -> dict:
    """The same case without its ``[[nonlinear_forces]]`` (its simulations stay on the general path)."""
    out = copy.deepcopy(raw)
    del out["nonlinear_forces"]
    return out


RECORDS = ("motion", "velocity", "excitation_force", "connector_force", "drift_force",
           "mean_drift_force", "element_force", "element_names", "dof_names")


def _read(path: Path) -> dict[str, dict[str, np.ndarray]]:
    out: dict[str, dict[str, np.ndarray]] = {}
    with h5py.File(path, "r") as f:
        for name, g in f.get("simulations", {}).items():
            out[name] = {k: g[k][()] for k in RECORDS if k in g}
            out[name]["impacts"] = g["impacts/time"][()] if "impacts" in g else None
            out[name]["mean"] = g["statistics/mean"][()]
            out[name]["std"] = g["statistics/std"][()]
    return out


@pytest.fixture(scope="module")
def memo() -> Memo:
    return Memo()


@pytest.fixture(scope="module")
def simulate(memo, tmp_path_factory):
    """raw case -> its simulations' records (run once per distinct case)."""
    return simulator(memo, tmp_path_factory.mktemp("composition_td"))


def simulator(memo: Memo, root: Path):
    """The function of the ``simulate`` fixture: each case run in a folder of ``root``."""
    done: dict[str, dict] = {}

    def run(raw: dict) -> dict[str, dict[str, np.ndarray]]:
        key = repr(raw)
        if key not in done:
            folder = root / f"case{len(done)}"
            folder.mkdir()
            case = case_from_dict(raw, path=folder / "pair.toml")
            Pipeline(case, folder / "results.h5", solvers=memo.solvers()).simulate()
            done[key] = _read(folder / "results.h5")
        return done[key]
    return run


def _names(values) -> list[str]:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in values]


def _same_runs(a: dict, b: dict, what: str, tol: float = 1e-12) -> None:
    """The runs of two cases are the same: the same simulations, records equal to ``tol``
    relative to each record's largest value (default round-off: the general path's element
    sums differ in the last bits)."""
    assert sorted(a) == sorted(b), what
    for name in a:
        skip = {"impacts", "element_force", "element_names", "dof_names"}
        keys = set(a[name]) - skip
        assert keys == set(b[name]) - skip, (what, name)
        assert list(a[name]["dof_names"]) == list(b[name]["dof_names"]), (what, name)
        for k in sorted(keys):
            x, y = np.asarray(a[name][k]), np.asarray(b[name][k])
            if y.size == 0:              # no connectors: no connector forces
                assert x.size == 0, (what, name, k)
                continue
            np.testing.assert_allclose(x, y, rtol=0.0, atol=tol * max(np.abs(y).max(), 1e-300),
                                       err_msg=f"{what}: {name}.{k}")


# -- a feature the time domain does not see --------------------------------------------------
UNSEEN = [("configurations", "newman"), ("configurations", "qtf_own"), ("configurations", "contacts"),
          ("variants", "newman"), ("variants", "qtf_own"), ("variants", "contacts"),
          ("mean_drift", "contacts")]
"""(a feature that does not act in ``simcat simulate``, a feature that does)."""


@pytest.mark.parametrize("pair", default_and_slow(UNSEEN, [("variants", "contacts"),
                                                          ("configurations", "contacts")], "+".join),
                         ids="+".join)
def test_a_feature_the_simulation_does_not_see_leaves_its_run_as_it_is(pair, simulate) -> None:
    """configurations, variants and mean_drift (without a drift_force) x a simulation feature:
    the simulations run the main configuration's system, as the case without the feature runs
    it (a second configuration has its own database; a variant acts in the frequency domain and
    in sweeps; the mean drift alone is a frequency-domain output): every record equal, on the
    main configuration's DOFs."""
    unseen, seen = pair
    both, alone = simulate(raw_of(unseen, seen)), simulate(raw_of(seen))
    _same_runs(both, alone, "+".join(pair))
    for run in both.values():
        assert _names(run["dof_names"])[::6] == ["a.surge", "b.surge"]
        assert np.abs(run["motion"]).max() > 0


# -- a fender that never closes its gap --------------------------------------------------------
OPEN_FENDER = ["gap_lid", "probes", "newman", "qtf_own", "moorings", "grading"]


def _short(raw: dict) -> dict:
    """The moored runs 40 s long (MoorDyn's lines cost most of a run)."""
    for sim in raw["simulations"]:
        sim.update(duration=40.0, ramp=10.0)
    return raw


@pytest.mark.parametrize("feature", default_and_slow(OPEN_FENDER, ["gap_lid"]))
def test_a_fender_that_never_closes_leaves_the_run_of_a_feature(feature, simulate) -> None:
    """contacts x a feature: the fender between the boxes (6 m apart) never closes in this sea,
    so the run equals the same case's without the fender, on the same general path, to
    round-off; its force stays zero and it records no impact. With moorings the two runs take
    the general path's two integrators (the fender and the lines: the events path, the lines'
    K_lin in its exact exponential; the lines alone: ETDRK4, fourth order on their force):
    equal to 1e-6 (measured 1.9e-7 at this dt = 0.2 s, 1.1e-8 at 0.1 s: ETDRK4's order 4)."""
    raw = raw_of(feature, "contacts")
    if feature == "moorings":
        raw = _short(raw)
    assert all(s.get("integrator") == "general" for s in raw["simulations"])
    both, without = simulate(raw), simulate(without_fender(raw))
    _same_runs(both, without, f"{feature}+contacts", 1e-6 if feature == "moorings" else 1e-12)
    for run in both.values():
        assert _names(run["element_names"])[0] == "fender"
        assert np.all(run["element_force"][:, 0] == 0.0)
        if run["impacts"] is not None:
            assert run["impacts"].size == 0


# -- the drift models in a regular wave ----------------------------------------------------------
OMEGA = 0.9
"""[rad/s], a frequency of the database's grid (0.3 to 1.7 by 0.2)."""

HEIGHT = 1.0
"""[m]: amplitude 0.5 m."""


def _regular(name: str, drift: str) -> dict:
    return {"name": name, "waves": "regular", "height": HEIGHT, "period": 2 * np.pi / OMEGA,
            "heading": 90.0, "duration": 60.0, "dt": 0.1, "ramp": 20.0, "drift_force": drift}


def fd_run(raw: dict, memo: Memo, folder: Path):
    """The pair's frequency domain (the same database and connectors as its simulations): the
    run, its pipeline and the indices (heading, frequency) of the beam sea at ``OMEGA``."""
    folder.mkdir()
    p = Pipeline(case_from_dict(raw, path=folder / "pair.toml"), folder / "results.h5",
                 solvers=memo.solvers())
    db = p.database()
    w = int(np.flatnonzero(np.isclose(db.omega, OMEGA))[0])
    b = int(np.flatnonzero(np.isclose(np.rad2deg(db.heading), 90.0))[0])
    return p.raos(), p, (b, w)


def _frequency_domain(raw: dict, memo: Memo, folder: Path):
    """The pair's main RAOs and (heading, frequency) indices of :func:`fd_run`."""
    run, _, index = fd_run(raw, memo, folder)
    return run.raos["main"], index


DRIFT_IN_REGULAR = {"newman": "mean_drift", "qtf": "mean_drift"}
"""A model's mean force in a regular wave of amplitude a is a^2 times the frequency domain's
mean drift at its frequency: Newman's from the design drift (``mean_drift``), and the own QTF's
diagonal is made that same drift (Newman's form of the difference added to every pair,
:func:`simcat.hydro.qtf.qtf_matrix`), so both give ``mean_drift``."""


@pytest.mark.parametrize("drift", default_and_slow(["newman", "qtf"], ["qtf"]))
def test_a_groups_drift_force_in_a_regular_wave_is_its_mean_drift(drift, simulate, memo, tmp_path) -> None:
    """group x newman, group x qtf_own: in a regular beam sea at a grid frequency, the group's
    slow drift force after the ramp is constant and equals (H/2)^2 times the mean drift of the
    group's own RAOs (the frequency domain of the same case) on every DOF, to round-off
    (measured 1e-16 relative): the drift is built for the group's six DOFs, not its hulls'."""
    raw = raw_of("group", "newman" if drift == "newman" else "qtf_own")
    raw["simulations"] = [_regular("reg", drift)]
    run = simulate(raw)["reg"]
    rao, (b, w) = _frequency_domain(raw, memo, tmp_path / "fd")
    assert rao.dof_names[:6] == ("cat.surge", "cat.sway", "cat.heave", "cat.roll", "cat.pitch", "cat.yaw")
    expected = (HEIGHT / 2) ** 2 * getattr(rao, DRIFT_IN_REGULAR[drift])[b, w]
    assert np.abs(expected[[1, 2]]).min() > 10.0            # sway and heave drift of some N
    np.testing.assert_allclose(run["mean_drift_force"], expected, rtol=0,
                               atol=1e-9 * np.abs(expected).max())


@pytest.mark.slow
def test_newman_and_the_qtf_in_one_case_each_run_as_alone(simulate, memo, tmp_path) -> None:
    """newman x qtf_own: two simulations of one case, one with each model: each run equals
    the run of its feature alone; in a regular wave each model's force is a^2 times the design
    drift (the own QTF's diagonal is made the mean drift the model uses)."""
    both = simulate(raw_of("newman", "qtf_own"))
    assert sorted(both) == ["sea", "sea_qtf"]
    _same_runs({"sea": both["sea"]}, simulate(raw_of("newman")), "newman in newman+qtf_own")
    _same_runs({"sea_qtf": both["sea_qtf"]}, simulate(raw_of("qtf_own")), "qtf in newman+qtf_own")
    raw = raw_of("newman", "qtf_own")
    raw["simulations"] = [_regular("reg", "newman"), _regular("reg_qtf", "qtf")]
    runs = simulate(raw)
    rao, (b, w) = _frequency_domain(raw, memo, tmp_path / "fd")
    for name, drift in (("reg", "newman"), ("reg_qtf", "qtf")):
        expected = (HEIGHT / 2) ** 2 * getattr(rao, DRIFT_IN_REGULAR[drift])[b, w]
        np.testing.assert_allclose(runs[name]["mean_drift_force"], expected, rtol=0,
                                   atol=1e-9 * np.abs(expected).max(), err_msg=name)


# -- a sweep's task is its base simulation ---------------------------------------------------------
SWEPT = ["configurations", "group", "gap_lid", "probes", "mean_drift", "qtf_own", "hinge", "grading"]


@pytest.mark.parametrize("feature", default_and_slow(SWEPT, ["group", "hinge"]))
def test_a_sweeps_task_is_its_base_simulation(feature, memo, tmp_path) -> None:
    """sweeps x a feature: the sweep's one task (the base simulation's sea: its Hs, Tp,
    heading and seed) has the statistics of the base simulation run by ``simcat simulate`` on
    the same case (mean and standard deviation of every DOF and connector force after the
    ramp, to round-off): the sweep runs the feature's system (the group's DOFs, the lid's or
    the probes' database, the QTF's drift force) as the simulation does."""
    raw = raw_of(feature, "sweeps")
    if feature == "qtf_own":
        raw["sweeps"][0]["simulation"] = "sea_qtf"       # the run with the QTF's drift force
    sweep_against_simulation(raw, memo, tmp_path, drift=feature == "qtf_own",
                             first="cat.surge" if feature in ("group", "hinge") else "a.surge",
                             hinge=feature == "hinge")


def sweep_against_simulation(raw: dict, memo: Memo, folder: Path, *, drift: bool, first: str,
                             hinge: bool = False) -> None:
    """Run the base simulation of the case's sweep and the sweep (one task); the task's mean
    and std of every DOF and connector force equal the simulation's."""
    from simcat.app.sweep import run_sweep

    p = Pipeline(case_from_dict(raw, path=folder / "pair.toml"), folder / "results.h5",
                 solvers=memo.solvers())
    base = raw["sweeps"][0]["simulation"]
    p.simulate(only=base)
    spec = p.case.stages.sweeps[0]
    assert len(spec.tasks()) == 1
    run_sweep(p, spec, workers=0)
    with h5py.File(p.path, "r") as f:
        stats = {k: f[f"simulations/{base}/statistics/{k}"][()] for k in ("mean", "std")}
        names = _names(f[f"simulations/{base}/statistics/names"][()])
        tasks = {k: f[f"sweeps/ops/tasks/{k}"][()] for k in ("mean", "std")}
        dofs = _names(f[f"simulations/{base}/dof_names"][()])
        has_drift = f"simulations/{base}/drift_force" in f
    assert has_drift == drift
    assert dofs[0] == first and ("cat.hinge" in dofs) == hinge
    for k in ("mean", "std"):
        m = len(names)
        np.testing.assert_allclose(tasks[k][0, :m], stats[k], rtol=1e-9,
                                   atol=1e-12 * np.abs(stats[k]).max(), err_msg=f"{folder}: {k}")


@pytest.mark.slow
@pytest.mark.parametrize("drift", ["qtf", "newman"])
def test_a_moored_runs_drift_is_that_of_the_moored_motions(drift, simulate, memo, tmp_path) -> None:
    """qtf_own x moorings (and Newman's drift with the lines): the drift is quadratic in the
    first-order motions, which the nearly taut lines change: in a regular beam sea the moored
    run's drift force is (H/2)^2 times the mean drift of the frequency domain's moored RAOs
    (the lines' linearised stiffness at their equilibrium and their dynamics), to round-off,
    and differs from the unmoored RAOs' by more than 2 % of its sway/heave peak. Before, the drift took the RAOs
    without the lines (box a at 0.9 rad/s: the QTF's sway drift 93 % off, its heave 300 %;
    Newman's sway 4 %, heave 37 %)."""
    feature = "qtf_own" if drift == "qtf" else "newman"
    raw = raw_of(feature, "moorings")
    raw["simulations"] = [dict(_regular("reg", drift), duration=30.0, ramp=10.0, integrator="general")]
    run = simulate(raw)["reg"]
    rao, (b, w) = _frequency_domain(raw, memo, tmp_path / "fd")
    expected = (HEIGHT / 2) ** 2 * getattr(rao, DRIFT_IN_REGULAR[drift])[b, w]
    np.testing.assert_allclose(run["mean_drift_force"], expected, rtol=0,
                               atol=1e-9 * np.abs(expected).max())
    free = raw_of(feature, "moorings")
    del free["moorings"]
    free_rao, _ = _frequency_domain(free, memo, tmp_path / "free")
    unmoored = (HEIGHT / 2) ** 2 * getattr(free_rao, DRIFT_IN_REGULAR[drift])[b, w]
    assert np.abs(unmoored - expected)[[1, 2]].max() > 0.02 * np.abs(expected)[[1, 2]].max()


@pytest.mark.parametrize("drift", default_and_slow(["newman", "qtf"], ["newman"]))
def test_a_moored_sweeps_drift_is_the_direct_runs(drift, memo, tmp_path) -> None:
    """moorings x newman x sweeps (and x qtf_own): the sweep's task builds its drift force
    from the moored RAOs as ``simcat simulate`` does (the lines' K_lin at equilibrium and
    their dynamics): the task's drift force (the run's inputs as the task makes them) equals
    the direct run's record to 1e-9 of its largest value (the same arithmetic; round-off),
    the task's mean and std equal the direct run's, and the drift of the RAOs without the
    lines (what the task took before) differs from it by more than 2 % of its sway/heave peak."""
    from simcat.app.sweep import variant_model
    from simcat.timedomain.recipe import RunSpec, prepare

    feature = "qtf_own" if drift == "qtf" else "newman"
    raw = raw_of(feature, "moorings", "sweeps")
    base = "sea_qtf" if drift == "qtf" else "sea"
    raw["sweeps"][0]["simulation"] = base
    for sim in raw["simulations"]:           # the moored runs shorter (MoorDyn's lines)
        sim.update(duration=40.0, ramp=10.0)
    sweep_against_simulation(raw, memo, tmp_path, drift=True, first="a.surge")
    p = Pipeline(case_from_dict(raw, path=tmp_path / "pair.toml"), tmp_path / "results.h5",
                 solvers=memo.solvers())
    with h5py.File(p.path, "r") as f:
        direct = f[f"simulations/{base}/drift_force"][()]
    spec = p.case.stages.sweeps[0]
    model = variant_model(p, spec, "base")
    run = RunSpec.of_simulation(spec.simulation, sea=spec.sea(spec.tasks()[0]),
                                elements=model.elements, outputs=("connector_force",))
    try:
        task = prepare(model.system, run, discretisation=model.discretisation,
                       mean_drift=model.mean_drift).drift
        unmoored = prepare(p.system(), run, discretisation=model.discretisation).drift
    finally:
        model.elements.close()
    assert task is not None and unmoored is not None
    scale = np.abs(direct).max()
    np.testing.assert_allclose(task, direct, rtol=0, atol=1e-9 * scale)
    peak = np.abs(direct[:, [1, 2]]).max()
    assert np.abs(unmoored - direct)[:, [1, 2]].max() > 0.02 * peak


def test_a_moored_sweeps_variants_take_their_own_moored_drift(memo, tmp_path) -> None:
    """variants x moorings x newman x sweeps: a variant's task builds its drift from its own
    moored RAOs: the variant of damping alone (the main equilibrium, its lines' dynamics
    reused) and the variant that ties box a to the earth (another equilibrium, the lines'
    dynamics about it) each have the mean drift of the case with the variant's set applied
    directly (its base model, the stored statics and dynamics) to 1e-9 of its largest value
    (round-off: the same static solve on the same C; measured within 1e-15), not that of the
    variant's RAOs without the lines (more than 2 % off in sway or heave)."""
    import dataclasses

    from simcat.app.sweep import variant_model

    raw = raw_of("variants", "newman", "moorings", "sweeps")
    tie = {"connectors[0].body_b": "earth"}
    raw["variants"].append({"name": "tie", "set": tie})
    raw["sweeps"][0]["variants"] = ["base", "damped", "tie"]
    p = Pipeline(case_from_dict(raw, path=tmp_path / "pair.toml"), tmp_path / "results.h5",
                 solvers=memo.solvers())
    spec = p.case.stages.sweeps[0]
    sets = {"damped": raw["variants"][0]["set"], "tie": tie}
    offsets = {}
    for name, values in sets.items():
        model = variant_model(p, spec, name)
        offsets[name] = model.elements.settle()
        model.elements.close()
        direct_raw = copy.deepcopy(raw)
        del direct_raw["variants"], direct_raw["sweeps"][0]["variants"]
        for key, value in values.items():        # the set, applied directly
            table, field = key.split(".")
            array, index = table.rstrip("]").split("[")
            direct_raw[array][int(index)][field] = value
        folder = tmp_path / name
        folder.mkdir()
        q = Pipeline(case_from_dict(direct_raw, path=folder / "pair.toml"), folder / "results.h5",
                     solvers=memo.solvers())
        direct = variant_model(q, q.case.stages.sweeps[0], "base")
        direct.elements.close()
        expected = direct.mean_drift
        np.testing.assert_allclose(model.mean_drift, expected, rtol=0,
                                   atol=1e-9 * np.abs(expected).max(), err_msg=name)
        free = dataclasses.replace(model.system, drift_connectors=None, drift_impedance=None)
        off = np.abs(free.mean_drift() - expected)[..., [1, 2, 7, 8]].max()
        assert off > 0.02 * np.abs(expected)[..., [1, 2, 7, 8]].max(), name
    assert np.abs(offsets["tie"] - offsets["damped"]).max() > 1e-3     # another equilibrium

"""Features compose, the time domain's pairs (tests/test_composition.py holds the table): the
simulations and sweeps of the tiny composition case with a second configuration, a variant,
a group, the gap lid, the probes, the drift models, a fender and mooring lines.

Every case runs through :class:`simcat.app.pipeline.Pipeline` as ``simcat simulate`` and
``simcat sweep`` run it. Its solvers remember the BEM by its input key
(:func:`simcat.hydro.bem.bem_input_hash`, as a stored database is reused) and the radiation fit
by its inputs (the database's omega, A, B, A_inf, the system matrices and ``[radiation]``), so
the cases of a pair share them; the fit is coarse (``FAST_FIT``: the comparisons hold any
model, the same on both sides). The simulations are 100-s JONSWAP records at dt = 0.2 s.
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

SAME_RUN = dict(rtol=1e-12, atol=0.0)
"""The same system, sea and integrator: equal to round-off."""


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
    root = tmp_path_factory.mktemp("composition_td")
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


def _same_runs(a: dict, b: dict, what: str) -> None:
    """The runs of two cases are the same: the same simulations, records equal to round-off
    (relative to each record's largest value: the general path's element sums differ in the
    last bits)."""
    assert sorted(a) == sorted(b), what
    for name in a:
        skip = {"impacts", "element_force", "element_names", "dof_names"}
        keys = set(a[name]) - skip
        assert keys == set(b[name]) - skip, (what, name)
        assert list(a[name]["dof_names"]) == list(b[name]["dof_names"]), (what, name)
        for k in sorted(keys):
            x, y = np.asarray(a[name][k]), np.asarray(b[name][k])
            np.testing.assert_allclose(x, y, rtol=0.0, atol=1e-12 * max(np.abs(y).max(), 1e-300),
                                       err_msg=f"{what}: {name}.{k}")


# -- a feature the time domain does not see --------------------------------------------------
UNSEEN = [("configurations", "newman"), ("configurations", "qtf_own"), ("configurations", "contacts"),
          ("variants", "newman"), ("variants", "qtf_own"), ("variants", "contacts"),
          ("mean_drift", "contacts")]
"""(a feature that does not act in ``simcat simulate``, a feature that does)."""


@pytest.mark.parametrize("pair", UNSEEN, ids="+".join)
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
OPEN_FENDER = ["gap_lid", "probes", "newman", "qtf_own", "moorings"]


def _short(raw: dict) -> dict:
    """The moored runs 40 s long (MoorDyn's lines cost most of a run)."""
    for sim in raw["simulations"]:
        sim.update(duration=40.0, ramp=10.0)
    return raw


@pytest.mark.parametrize("feature", OPEN_FENDER)
def test_a_fender_that_never_closes_leaves_the_run_of_a_feature(feature, simulate) -> None:
    """contacts x a feature: the fender between the boxes (6 m apart) never closes in this sea,
    so the run equals the same case's without the fender, on the same general path, to
    round-off; its force stays zero and it records no impact."""
    raw = raw_of(feature, "contacts")
    if feature == "moorings":
        raw = _short(raw)
    assert all(s.get("integrator") == "general" for s in raw["simulations"])
    both, without = simulate(raw), simulate(without_fender(raw))
    _same_runs(both, without, f"{feature}+contacts")
    for run in both.values():
        assert _names(run["element_names"])[0] == "fender"
        assert np.all(run["element_force"][:, 0] == 0.0)
        if run["impacts"] is not None:
            assert run["impacts"].size == 0

"""The features of tests/test_composition.py: a tiny base case (two 20 x 8 x 2 m boxes tied by
a spring, 4 m panels, 8 frequencies) and one snippet (a dict of TOML tables) a feature, merged
into the base to build a pair with :func:`simcat.app.loader.case_from_dict`."""

from __future__ import annotations

import atexit
import copy
import shutil
import tempfile
from pathlib import Path
from typing import Any


def _box(name: str, y: float) -> dict:
    return {"name": name, "hull": {"type": "box", "length": 20.0, "beam": 8.0, "draft": 2.0},
            "position": [0.0, y, 0.0], "center_of_gravity": [0.0, 0.0, -0.5],
            "radii_of_gyration": [2.6, 6.0, 6.2],
            "extra_damping": {"fraction_of_critical": [0.0] * 6}}


def _line(name: str, body: str, y: float, side: float) -> dict:
    return {"name": name, "type": "line", "anchor": [side * 190.0, y, -60.0], "body": body,
            "point": [side * 10.0, y, -1.0], "length": 190.0, "segments": 15,
            "line_type": {"diameter": 0.06, "mass_per_length": 60.0, "ea": 3.0e8}}


SEA = {"name": "sea", "waves": "jonswap", "hs": 1.0, "tp": 8.0, "heading": 90.0, "seed": 1,
       "duration": 100.0, "dt": 0.2, "ramp": 20.0, "allow_outside_band": True}

BASE = {"name": "pair", "environment": {"water_depth": "infinite"}, "mesh": {"panel_size": 4.0},
        "hydrodynamics": {"omega": {"start": 0.3, "stop": 1.7, "num": 8}, "headings": [90.0, 180.0]},
        "bodies": [_box("a", -7.0), _box("b", 7.0)],
        "connectors": [{"name": "tie", "type": "spring", "body": "a", "body_b": "b",
                        "point": [0.0, 0.0, 0.0], "stiffness": [2e5, 2e5, 2e5, 0.0, 0.0, 0.0]}],
        "frequency_domain": {"figures": False}, "radiation": {"accept_below_target": True}}

HINGE = {"name": "hinge", "kind": "hinge", "point": [0.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0],
         "body": "a", "body_b": "b"}

FEATURES: dict[str, dict[str, Any]] = {
    "configurations": {"configurations": [{"name": "pair", "members": ["a", "b"]},
                                          {"name": "single", "members": ["a"]}]},
    "group": {"groups": [{"name": "cat", "members": ["a", "b"]}]},
    "variants": {"variants": [{"name": "damped", "set": {
        "bodies[0].extra_damping": {"fraction_of_critical": [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]}}}]},
    "gap_lid": {"mesh": {"gap_lid": {"epsilon": 0.02}}},
    "probes": {"wave_probes": [{"name": "p1", "position": [0.0, 0.0]}]},
    "mean_drift": {"hydrodynamics": {"mean_drift": True}},
    "newman": {"hydrodynamics": {"mean_drift": True}, "simulations": [dict(SEA, drift_force="newman")]},
    "qtf_own": {"hydrodynamics": {"mean_drift": True, "qtf": {"strip": 0.5}},
                "simulations": [dict(SEA, name="sea_qtf", drift_force="qtf")]},
    "hinge": {"groups": [{"name": "cat", "members": ["a", "b"], "modes": [HINGE]}]},
    "contacts": {"simulations": [dict(SEA, integrator="general")],
                 "nonlinear_forces": [{"name": "fender", "type": "contact", "body": "a",
                                       "point": [0.0, -3.0, 0.0], "body_b": "b",
                                       "point_b": [0.0, 3.0, 0.0], "normal": [0.0, 1.0, 0.0],
                                       "stiffness": 1.0e6, "damping": 1.0e5}]},
    "moorings": {"environment": {"water_depth": 60.0}, "simulations": [dict(SEA, integrator="general")],
                 "moorings": [_line("a_fwd", "a", -7.0, 1.0), _line("a_aft", "a", -7.0, -1.0),
                              _line("b_fwd", "b", 7.0, 1.0), _line("b_aft", "b", 7.0, -1.0)]},
    "sweeps": {"simulations": [dict(SEA)],
               "sweeps": [{"name": "ops", "simulation": "sea", "hs": [1.0], "tp": [8.0],
                           "heading": [90.0], "seeds": 1}]},
    "grading": {"mesh": {"grading": "cosine"}},
}
"""One snippet a feature. A group (with or without a hinge) replaces the spring tie, which
would join two members of one rigid body."""


IMPORTED: dict[str, dict[str, Any]] = {
    "imported": {},
    "imported_qtf": {"simulations": [dict(SEA, name="sea_12d", drift_force="qtf")]},
}
"""The imported databases, paired with each feature above: ``[hydrodynamics] source`` = WAMIT
files of the base case (written by simcat's export from its BEM with the mean drift, so with
its ``.7`` and ``.9``), without (``imported``) or with (``imported_qtf``) its ``.12d`` QTF and a
simulation that uses it (:func:`imported_source`)."""

_SOURCES: dict[tuple[object, object], Path] = {}

MODES_SNIPPETS: dict[str, dict[str, Any]] = {
    "configurations": {"configurations": [{"name": "one", "members": ["cat"]},
                                          {"name": "two", "members": ["cat"]}]},
    "group": {"groups": [{"name": "g", "members": ["cat", "spare"]}]},
    "probes": {"wave_probes": [{"name": "p1", "position": [0.0, 20.0]}]},
    "hinge": {"groups": [{"name": "g", "members": ["cat", "spare"],
                          "modes": [dict(HINGE, body="cat", body_b="spare")]}]},
    "contacts": {"simulations": [dict(SEA, integrator="general")],
                 "nonlinear_forces": [{"name": "fender", "type": "contact", "body": "cat",
                                       "point": [0.0, 11.0, 0.0], "body_b": "earth",
                                       "point_b": [0.0, 61.0, 0.0], "normal": [0.0, 1.0, 0.0],
                                       "stiffness": 1.0e6, "damping": 1.0e5}]},
    "moorings": {"environment": {"water_depth": 60.0}, "simulations": [dict(SEA, integrator="general")],
                 "moorings": [_line("fwd_a", "cat", -7.0, 1.0), _line("aft_a", "cat", -7.0, -1.0),
                              _line("fwd_b", "cat", 7.0, 1.0), _line("aft_b", "cat", 7.0, -1.0)]},
}
"""The features' snippets on the imported-modes case, whose one body is ``cat`` (the others'
as they are); a group (with or without a hinge) takes a second box ``spare`` 40 m off."""


def imported_modes_source(depth: float | str = "infinite") -> Path:
    """The ``.1`` file of the hinged group's database (``hinge``: body ``cat``, its six DOFs and
    the hinge mode, WAMIT's NEWMDS = 1) as simcat's export writes it (made once a session)."""
    key = ("modes", depth)
    if key not in _SOURCES:
        from simcat.app.export import export_results
        from simcat.app.loader import case_from_dict
        from simcat.app.pipeline import Pipeline

        root = Path(tempfile.mkdtemp(prefix="simcat-composition-modes-"))
        atexit.register(shutil.rmtree, root, ignore_errors=True)
        raw = pair_raw("hinge")
        raw["environment"]["water_depth"] = depth
        (root / "src").mkdir()
        p = Pipeline(case_from_dict(raw, path=root / "src" / "src.toml"), root / "src" / "results.h5")
        p.raos()
        export_results(p.path, "wamit", root / "wamit")
        _SOURCES[key] = root / "wamit" / "src.1"
    return _SOURCES[key]


def modes_raw(feature: str | None = None, *, source: Path | None = None) -> dict:
    """The imported-modes case: one body ``cat`` (a box hull spanning both boxes and the gap, for
    the checks; its mass and 6x6 inertia those of the hinged group, its hinge mode's mass
    from the group's), ``[hydrodynamics] source`` = :func:`imported_modes_source`, and a
    feature's snippet (:data:`MODES_SNIPPETS`, else the feature's own)."""
    from simcat.app.loader import case_from_dict

    group = case_from_dict(pair_raw("hinge"), path=Path("hinge.toml"))
    from simcat.hydro.bodies import body_matrices, configuration_bodies

    env = group.environment
    mass, _ = body_matrices(configuration_bodies(group, None), rho=env.rho, g=env.g)
    raw = copy.deepcopy(BASE)
    raw["connectors"] = []
    raw["bodies"] = [{"name": "cat", "hull": {"type": "box", "length": 20.0, "beam": 22.0, "draft": 2.0},
                      "position": [0.0, 0.0, 0.0], "center_of_gravity": [0.0, 0.0, -0.5],
                      "mass": float(mass[0, 0]), "allow_mass_mismatch": True,
                      "inertia_matrix": mass[:6, :6].tolist(),
                      "modes": [{"name": "hinge", "mass": float(mass[6, 6]),
                                 "coupling_mass": mass[:6, 6].tolist(), "stiffness": 0.0}],
                      "extra_damping": {"fraction_of_critical": [0.0] * 6}}]
    if feature in ("group", "hinge"):
        raw["bodies"].append(_box("spare", 40.0))
    if feature is not None:
        _merge(raw, MODES_SNIPPETS.get(feature, FEATURES[feature]))
    if feature in ("contacts", "moorings"):
        for sim in raw.get("simulations", []):
            sim["integrator"] = "general"
    own = {k: v for k, v in raw["hydrodynamics"].items() if k in ("mean_drift", "qtf")
           and feature in ("mean_drift", "qtf_own")}
    if source is None:
        source = imported_modes_source(raw["environment"]["water_depth"])
    raw["hydrodynamics"] = {**own, "source": str(source)}
    return raw


def imported_source(depth: float | str = "infinite", qtf: bool = False) -> Path:
    """The ``.1`` file of the base case's database as WAMIT files (made once a session): a
    BEM with the mean drift and a 0.5 rad/s QTF strip, its RAOs (the spring tie), exported by
    :func:`simcat.app.export.export_results`; ``qtf=False`` leaves the ``.12d`` out."""
    key = (depth, qtf)
    if key not in _SOURCES:
        from simcat.app.export import export_results
        from simcat.app.loader import case_from_dict
        from simcat.app.pipeline import Pipeline

        root = Path(tempfile.mkdtemp(prefix="simcat-composition-"))
        atexit.register(shutil.rmtree, root, ignore_errors=True)
        raw = pair_raw("qtf_own")
        raw["environment"]["water_depth"] = depth
        folder = root / "src"
        folder.mkdir()
        p = Pipeline(case_from_dict(raw, path=folder / "src.toml"), folder / "results.h5")
        p.raos()
        files = export_results(p.path, "wamit", root / "wamit")
        for q in (True, False):
            out = root / ("qtf" if q else "plain")
            out.mkdir()
            for f in files:
                if q or f.suffix != ".12d":
                    shutil.copy(f, out / f.name)
            _SOURCES[(depth, q)] = out / "src.1"
    return _SOURCES[key]


def _merge(raw: dict, snippet: dict) -> dict:
    """``snippet`` into ``raw``: tables merged key by key; ``[[simulations]]`` and
    ``[[configurations]]`` entries of the same name merged key by key (the simulation ``sea``
    of two features: one run with both features' keys), others appended; any other array
    replaced (a group ``cat`` with its hinge replaces the group ``cat``)."""
    for key, value in snippet.items():
        if isinstance(value, dict) and isinstance(raw.get(key), dict):
            _merge(raw[key], value)
        elif key in ("simulations", "configurations") and isinstance(raw.get(key), list):
            by_name = {e["name"]: e for e in raw[key]}
            for entry in value:
                if entry["name"] in by_name:
                    by_name[entry["name"]].update(copy.deepcopy(entry))
                else:
                    raw[key].append(copy.deepcopy(entry))
        else:
            raw[key] = copy.deepcopy(value)
    return raw


def pair_raw(*features: str, source: Path | None = None) -> dict:
    """The base case with the features' snippets merged in, in the order given; an imported
    database's file is made by :func:`imported_source` unless ``source`` is given (a case
    refused on load never reads it)."""
    raw = copy.deepcopy(BASE)
    for name in features:
        _merge(raw, FEATURES[name] if name in FEATURES else IMPORTED[name])
    imported = [f for f in features if f in IMPORTED]
    if imported:
        # the file's database replaces the BEM's inputs; the drift of simcat's own BEM stays
        # asked for by the features that ask for it (mean_drift, qtf_own), not by newman
        depth = raw["environment"]["water_depth"]
        own = {k: v for k, v in raw["hydrodynamics"].items() if k in ("mean_drift", "qtf")
               and {"mean_drift", "qtf_own"} & set(features)}
        if source is None:
            source = imported_source(depth, "imported_qtf" in imported)
        raw["hydrodynamics"] = {**own, "source": str(source)}
    if "group" in features or "hinge" in features:
        raw["connectors"] = []
    if "group" in features and "hinge" in features:
        raw["groups"] = copy.deepcopy(FEATURES["hinge"]["groups"])
    if "contacts" in features or "moorings" in features:
        for sim in raw.get("simulations", []):    # the fast path takes neither
            sim["integrator"] = "general"
    if "configurations" in features and ("group" in features or "hinge" in features):
        raw["configurations"].append({"name": "cat", "members": ["cat"]})   # the group in one
    return raw

"""The artefact store: each derived artefact in the results file with the hash of its inputs.

An artefact (a configuration's BEM database, its condensed connectors, its system matrices,
its radiation fit, a simulation) is an HDF5 group whose attribute ``input_hash`` is
:func:`artefact_key` of exactly the inputs it was computed from: the keys of the artefacts it
builds on and the typed specs of the case tables it reads. :func:`current` finds a stored
artefact whose key matches and whose numbers are all finite; anything else is computed again.
A change to an input changes the key; a change to anything else (a plot option, another
simulation's sea state) does not.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .. import __version__
from ..versions import STAGE_VERSIONS

log = logging.getLogger(__name__)

KEY_ATTRIBUTE = "input_hash"


def canonical(value: Any) -> Any:
    """A JSON-able form of ``value`` that two equal inputs share and two different ones do not.

    Dataclasses by type name and fields (but those marked ``metadata={"keyed": False}``),
    arrays by dtype, shape and a digest of their bytes, paths of existing files by a digest of
    their contents, floats by ``repr`` (NaN and inf included). Raises ``TypeError`` for what
    it cannot represent faithfully (rather than hashing an object's address).
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        # a field marked ``metadata={"keyed": False}`` (where a spec came from, for messages)
        # is no input: the same case read by another path keys the same
        return {"__type__": type(value).__qualname__,
                **{f.name: canonical(getattr(value, f.name)) for f in dataclasses.fields(value)
                   if f.metadata.get("keyed", True)}}
    if isinstance(value, np.ndarray):
        arr = np.ascontiguousarray(value)
        if arr.dtype == object:
            return {"object_array": [canonical(v) for v in arr.ravel().tolist()], "shape": arr.shape}
        return {"dtype": arr.dtype.str, "shape": list(arr.shape),
                "sha256": hashlib.sha256(arr.tobytes()).hexdigest()}
    if isinstance(value, Path):
        if value.is_file():
            return {"file": value.name, "sha256": hashlib.sha256(value.read_bytes()).hexdigest()}
        return {"path": str(value)}
    if isinstance(value, enum.Enum):
        return f"{type(value).__qualname__}.{value.name}"
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, complex | np.complexfloating):
        return [repr(float(value.real)), repr(float(value.imag))]
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Mapping):
        return {str(k): canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    raise TypeError(f"cannot key an input of type {type(value).__name__}")


KIND_STAGES: dict[str, tuple[str, ...]] = {
    "imported": ("io",),
    "connectors": ("connectors",),
    "system": ("connectors", "freqdomain"),
    "radiation": ("radiation",),
    "rao": ("freqdomain",),
    "rao_figures": ("freqdomain",),
    "gap_resonance": ("freqdomain",),
    "moorings": ("timedomain",),
    "mooring_dynamics": ("timedomain",),
    "simulation": ("waves", "timedomain", "post"),
    "sweep_model": ("waves", "timedomain"),
    "sweep_task": ("waves", "timedomain", "post"),
}
"""The stages whose code computes each kind of artefact (the stages below them enter its key
through the keys of the artefacts it builds on). The BEM's key is
:func:`simcat.hydro.bem.bem_input_hash`, which carries the hydro stage's version."""


def artefact_key(kind: str, **inputs: Any) -> str:
    """SHA-256 of an artefact's kind, simcat's version, the versions of the stages that compute
    it (:data:`KIND_STAGES`, :data:`simcat.versions.STAGE_VERSIONS`) and its ``inputs``
    (:func:`canonical`). A kind not in :data:`KIND_STAGES` is an error."""
    if kind not in KIND_STAGES:
        raise KeyError(f"artefact kind {kind!r} has no stages in simcat.app.store.KIND_STAGES")
    versions = {s: STAGE_VERSIONS[s] for s in KIND_STAGES[kind]}
    text = json.dumps({"kind": kind, "simcat": __version__, "stages": versions, "inputs": canonical(inputs)},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def digest(*arrays: Any) -> str:
    """A short digest of some arrays (for keys that depend on computed matrices)."""
    h = hashlib.sha256()
    for a in arrays:
        arr = np.ascontiguousarray(np.asarray(a))
        h.update(arr.dtype.str.encode())
        h.update(str(arr.shape).encode())
        h.update(arr.tobytes())
    return h.hexdigest()


DB_NON_FINITE = ("drift/control_surface",)
"""Datasets of a stored BEM database where NaN is a value's meaning: the control surface's drift
of a body that has none, and of heave, roll and pitch where it is not made (a hull not wall-sided
at the waterline, a dissipative gap lid inside the surface)."""


RAO_NON_FINITE = ("mean_drift",)
"""Datasets of a stored RAO group (``rao/mean_drift*``) where NaN is a value's meaning: a method
that does not give a DOF (docs/drift.md: the control surface's, the spread, the far field below
kh = 2, a hinge mode's drift)."""


def current(path: str | Path, group: str, key: str, *, what: str,
            allow_non_finite: tuple[str, ...] = ()) -> bool:
    """Whether ``path`` holds ``group`` stored under ``key`` with finite numbers.

    Logs why a stored artefact is not reused when it exists but is stale or holds NaN/inf.
    ``allow_non_finite``: names of datasets or groups, relative to ``group``, where NaN is a
    stored value's meaning (e.g. the zero-crossing period of a quantity that never crosses).
    """
    path = Path(path)
    if not path.is_file():
        return False
    with h5py.File(path, "r") as f:
        if group not in f:
            return False
        g = f[group]
        if g.attrs.get(KEY_ATTRIBUTE) != key:
            if KEY_ATTRIBUTE in g.attrs:
                log.info("%s: inputs changed since it was stored; computing it again", what)
            return False
        skip = tuple(f"{g.name.rstrip('/')}/{n}" for n in allow_non_finite)
        bad = None
        for name in _numeric_datasets(g):
            if name.startswith(skip) if skip else False:
                continue
            if not np.all(np.isfinite(f[name][()])):
                bad = name
                break
        if bad is not None:
            log.warning("%s: stored %s holds non-finite values; not reused, computing it again",
                        what, bad)
            return False
    return True


def _numeric_datasets(group: h5py.Group) -> list[str]:
    names: list[str] = []

    def visit(name: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fc":
            names.append(obj.name)

    group.visititems(visit)
    return names


def mark(group: h5py.Group, key: str) -> None:
    """Record ``key`` as the inputs of the artefact stored in ``group``."""
    group.attrs[KEY_ATTRIBUTE] = key

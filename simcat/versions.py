"""The version of what each stage computes, carried by the keys of the artefacts it makes.

A stored artefact (a BEM database, condensed connectors, a radiation fit, RAOs, a simulation,
a sweep task) is reused while its key is unchanged; the key holds the version of every stage
whose code computed it (:func:`simcat.app.store.artefact_key`). A change to a stage that moves
any number it returns must bump that stage's version here, so that stored artefacts are
computed again instead of reused silently. ``tests/test_stage_versions.py`` recomputes a small
case per stage and compares it with the fingerprints frozen in
``tests/data/stage_fingerprints.json``: an output that changes while its stage's version
stays fails there (regenerate the file with ``python tests/test_stage_versions.py --write``
after bumping the version).
"""

from __future__ import annotations

STAGE_VERSIONS: dict[str, int] = {
    "hydro": 4,
    "connectors": 1,
    "freqdomain": 4,
    "radiation": 5,
    "waves": 1,
    "timedomain": 7,
    "post": 1,
    "io": 3,
}


def stage_version(stage: str) -> int:
    """The version of ``stage`` (a key of :data:`STAGE_VERSIONS`)."""
    return STAGE_VERSIONS[stage]

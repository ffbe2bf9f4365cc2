"""A configuration of some of another's hulls solved from that one's influence matrices.

The single barge of ``cases/catamaran_tow.toml`` is one of the twin barges alone: the same
panels, the same frequencies, depth and free surface. The twin's mesh, symmetric about xOz,
is handed to Capytaine as the reference half (the hull on the +y side) and its mirror image;
its influence matrices S and K are block-circulant, their first blocks the reference half's
own interaction. The single barge's mesh is that half translated horizontally (68.43 m along
y), with the same fore-aft symmetry and the same panel order, and the Green function of
uniform depth depends on the horizontal distance between two points only: the single's S and
K are the twin's first blocks, to round-off (the coordinates differ by the translation, so the
differences of coordinates agree to ~1e-15). :func:`solve_shared` solves both together, one
frequency after the other: the twin's problems build that frequency's matrices, the single's
take their leading blocks (:class:`simcat.hydro.green.SharedBlockEngine`) and factorise
only them (2 LUs of n/4 panels against the twin's 2 of n/2); no Green-function evaluation of
their own. The right-hand sides, forces and Froude-Krylov forces are Capytaine's for the
single's own body, so its database is its independent solve's to round-off and is keyed as
one (:func:`simcat.hydro.bem.bem_input_hash`).

Which configurations are solved together: :func:`simcat.hydro.reuse.sub_configurations`
(by hulls); whether the meshes allow it is checked here on the built meshes
(:func:`leading_blocks`); a configuration that does not fit is solved in the same call from
its own matrices.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np

from ..case import Case
from .blocks import BEMSetup, assemble_blocks, block_of, block_problems, solve_problems
from .database import HydroDB

log = logging.getLogger(__name__)

TRANSLATE_TOL = 1e-9
"""[-] Largest departure of a target mesh's vertices from a pure horizontal translate of the
source's reference half, relative to the largest coordinate (the meshes are built by the same
code, so they agree to ~1e-15)."""


def _planes(mesh: object) -> tuple[str, ...]:
    from capytaine.meshes.symmetric_meshes import ReflectionSymmetricMesh

    out = []
    while isinstance(mesh, ReflectionSymmetricMesh):
        out.append(str(mesh.plane))
        mesh = mesh.half
    return tuple(out)


def leading_blocks(source: object, target: object) -> int | None:
    """How many leading blocks of ``source``'s influence matrices are ``target``'s, or None.

    Parameters
    ----------
    source, target : capytaine mesh
        The meshes Capytaine builds the matrices of (``FloatingBody.mesh_including_lid``).

    Returns
    -------
    int or None
        2^q when ``source`` is a ``ReflectionSymmetricMesh`` whose half has the same nested
        planes of symmetry as ``target`` (q of them) and ``target``, merged, is that half's
        merged mesh translated horizontally (same faces, vertices within
        :data:`TRANSLATE_TOL`): ``target``'s S and K are then the first 2^q blocks of
        ``source``'s. None otherwise (no symmetry in ``source``, another structure, other
        panels, a vertical shift).
    """
    planes = _planes(source)
    if not planes or _planes(target) != planes[1:]:
        return None
    half = source.half.merged()  # type: ignore[attr-defined]
    other = target.merged()  # type: ignore[attr-defined]
    if half.nb_faces != other.nb_faces or not np.array_equal(half.faces, other.faces):
        return None
    a, b = np.asarray(half.vertices, dtype=float), np.asarray(other.vertices, dtype=float)
    if a.shape != b.shape or not len(a):
        return None
    shift = b[0] - a[0]
    scale = max(1.0, float(np.abs(a).max()), float(np.abs(b).max()))
    if abs(shift[2]) > TRANSLATE_TOL * scale or np.abs(b - a - shift).max() > TRANSLATE_TOL * scale:
        return None
    return 2 ** (len(planes) - 1)


def shared_problems(setups: Sequence[BEMSetup]) -> list:
    """The problems of ``setups`` frequency by frequency: at each frequency (then omega = inf)
    those of the first setup, then each other's, so that a target's problems follow the build
    of their source's matrices (Capytaine solves them in this order, grouped by frequency)."""
    main = setups[0]
    problems = []
    for w in main.omega:
        for s in setups:
            problems += block_problems(s, [float(w)])
    for s in setups:
        if s.infinite_frequency:
            problems += block_problems(s, [], infinite=True)
    return problems


def solve_shared(case: Case, configurations: Sequence[str], *, progress: bool = False) -> dict[str, HydroDB]:
    """Solve a configuration and configurations of some of its hulls together (module
    docstring).

    Parameters
    ----------
    case : Case
    configurations : sequence of str
        The source first (its whole mesh), then the others
        (:func:`simcat.hydro.reuse.sub_configurations`); all solved by Capytaine's own solve,
        without the mean drift.
    progress : bool
        Show Capytaine's progress bar.

    Returns
    -------
    dict
        Configuration name -> HydroDB, each its independent solve's to round-off.

    Raises
    ------
    ValueError
        For a configuration that needs the direct method or the mean drift.
    BEMError
        When some problems return non-finite values; the message names them.
    """
    from .bem import prepare_bem, uses_direct_solver
    from .green import bem_solver

    names = list(configurations)
    if case.hydrodynamics.mean_drift or any(uses_direct_solver(case, n) for n in names):
        raise ValueError(f"solve_shared: configurations {names} need the mean drift's panel fields or the "
                         "direct method")
    setups = [prepare_bem(case, n)[0] for n in names]
    solver = bem_solver(shared=True)
    engine = solver.engine
    source = setups[0].body.mesh_including_lid  # type: ignore[attr-defined]
    for name, s in zip(names[1:], setups[1:], strict=True):
        blocks = leading_blocks(source, s.body.mesh_including_lid)  # type: ignore[attr-defined]
        if blocks is None:
            log.info("configuration %r: its mesh is not a translate of a part of configuration %r's "
                     "(symmetry, panels): solved from its own influence matrices", name, names[0])
        else:
            engine.share(s.body.mesh_including_lid, source, blocks)  # type: ignore[attr-defined]
    results = solve_problems(shared_problems(setups), solver, progress=progress)
    out = {}
    for name, s in zip(names, setups, strict=True):
        mine = [r for r in results if r.problem.body is s.body]
        out[name] = assemble_blocks(s, [block_of(s, [float(w) for w in s.omega], mine)])
    log.info("configurations %s solved together: %d influence-matrix builds evaluated, %d taken from "
             "configuration %r's", names, engine.own_builds, engine.shared_builds, names[0])
    return out

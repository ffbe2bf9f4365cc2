"""The drift's field evaluation: potential and velocity of solved source distributions at points.

The mean drift (:mod:`simcat.hydro.drift`) and the QTF (:mod:`simcat.hydro.qtf`) need, at every
frequency, the potential and its gradient of every radiation and diffraction problem at the hull
panel centres, the waterline points and the control-surface points. Each is
``S sigma`` and ``grad S sigma`` with S Capytaine's panel-integrated Green function of the
frequency and sigma a problem's source strengths (the indirect method's).

:func:`green_fields` evaluates one matrix of the Green function and its gradient per frequency
for all the points, and applies it to all the problems at once (many right-hand sides, BLAS).
On a mesh with planes of symmetry (Capytaine's ``ReflectionSymmetricMesh``: the twin barges
have two) it evaluates the Green function from the reference part's panels only, as Capytaine's
own solve does: with g a reflection of the mesh (x -> -x and/or y -> -y; the Green function of
a horizontal sea bed and free surface is unchanged by it),

    S(x, g y) = S(g x, y),    grad_x S(x, g y) = g (grad S)(g x, y),

so the field of the sources on the reflected panel block b at a point x is the reference block's
at the point g_b x, its gradient's components with the signs of g_b. The points are closed under
the reflections first (a reflected point already among them, within 1e-9 of the mesh size, is
taken from them; the others are added): a symmetric set of points (the hull's centres, the
control surfaces of a symmetric case) costs a quarter of the full evaluation on two planes.
:func:`direct_fields` is the plain evaluation on the whole mesh (the reference of the tests).
"""

from __future__ import annotations

from typing import Any

import numpy as np

CHUNK = 256
"""Points per block of the Green function's matrices (memory: 4 x 16 x chunk x panels bytes)."""

MATCH_TOLERANCE = 1e-9
"""A reflected point within this fraction of the mesh's extent of a given point is that point."""


def symmetry_blocks(mesh: Any) -> tuple[Any, np.ndarray] | None:
    """The reference part of a mesh with planes of symmetry and the reflections of its blocks.

    Parameters
    ----------
    mesh : capytaine mesh
        The mesh whose merged form carries the sources (``body.mesh_including_lid``).

    Returns
    -------
    (reference, signs) or None
        ``reference`` a plain mesh of the first block; ``signs`` (nblocks, 3) the diagonal of
        the reflection taking it onto each block of ``mesh.merged()`` (in its face order), or
        None for a mesh without a plane of symmetry or whose blocks are not the reflections
        of the first face by face (checked on the panel centres).
    """
    from capytaine.meshes.symmetric_meshes import ReflectionSymmetricMesh

    planes = []
    part = mesh
    while isinstance(part, ReflectionSymmetricMesh):
        planes.append(part.plane)
        part = part.half
    if not planes:
        return None
    reference = part.merged() if hasattr(part, "merged") else part
    signs = [np.ones(3)]
    for plane in reversed(planes):      # the innermost reflection first: Capytaine's merged order
        flip = np.array([1.0, -1.0, 1.0]) if plane == "xOz" else np.array([-1.0, 1.0, 1.0])
        signs = signs + [s * flip for s in signs]
    sign = np.array(signs)
    merged = mesh.merged()
    centres = np.asarray(merged.faces_centers)
    ref_centres = np.asarray(reference.faces_centers)
    nq = len(ref_centres)
    if nq * len(sign) != len(centres):
        return None
    scale = max(float(np.ptp(centres, axis=0).max()), 1.0)
    for b, s in enumerate(sign):
        if not np.allclose(centres[b * nq:(b + 1) * nq], ref_centres * s, rtol=0.0, atol=1e-6 * scale):
            return None
    return reference, sign


def _closed_points(points: np.ndarray, sign: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Points closed under the reflections: (e, 3) (the given first) and, per reflection b and
    given point p, the row of g_b p, (nblocks, p)."""
    from scipy.spatial import cKDTree

    tree = cKDTree(points)
    extra: list[np.ndarray] = []
    index = np.empty((len(sign), len(points)), dtype=int)
    n_all = len(points)
    for b, s in enumerate(sign):
        image = points * s
        dist, near = tree.query(image, distance_upper_bound=MATCH_TOLERANCE * scale)
        found = np.isfinite(dist)
        index[b, found] = near[found]
        missing = np.flatnonzero(~found)
        index[b, missing] = n_all + np.arange(len(missing))
        n_all += len(missing)
        extra.append(image[missing])
    return np.concatenate([points, *extra]), index


def green_fields(green, sigma: np.ndarray, points: np.ndarray, mesh, gf: dict
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Potential and its gradient of source distributions at points (no jump term).

    Parameters
    ----------
    green : capytaine Green function
        The solver's (``solver.engine.green_function``).
    sigma : ndarray (faces, r) complex
        Source strengths [m/s per unit amplitude] of r problems, in ``mesh.merged()``'s order.
    points : ndarray (p, 3)
        Field points [m].
    mesh : capytaine mesh
        The mesh of the sources (``body.mesh_including_lid``).
    gf : dict
        ``free_surface``, ``water_depth`` [m], ``wavenumber`` [rad/m] of the frequency.

    Returns
    -------
    potential : ndarray (p, r) complex
        ``S sigma`` [m^2/s per unit amplitude].
    gradient : ndarray (p, 3, r) complex
        ``grad S sigma`` [m/s]; a point on a panel takes its principal value (add the jump
        ``sigma n / 2`` of the panel's own source for the fluid side).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    r = sigma.shape[1]
    if len(points) == 0:
        return np.zeros((0, r), complex), np.zeros((0, 3, r), complex)
    sym = symmetry_blocks(mesh)
    if sym is None:
        return direct_fields(green, sigma, points, mesh, gf)
    reference, sign = sym
    nb, nq = len(sign), int(reference.nb_faces)
    scale = max(float(np.ptp(np.asarray(reference.faces_centers), axis=0).max()), 1.0)
    closed, index = _closed_points(points, sign, scale)
    # the blocks' sources side by side: one product per chunk for every block and problem
    sig = np.concatenate([sigma[b * nq:(b + 1) * nq] for b in range(nb)], axis=1)      # (nq, nb r)
    pot = np.empty((len(closed), nb * r), dtype=complex)
    grad = np.empty((3, len(closed), nb * r), dtype=complex)
    for start in range(0, len(closed), CHUNK):
        stop = min(start + CHUNK, len(closed))
        S, G = green.evaluate(closed[start:stop], reference, early_dot_product=False,
                              diagonal_term_in_double_layer=False, **gf)
        pot[start:stop] = np.asarray(S) @ sig
        grad[:, start:stop] = np.asarray(G) @ sig
    potential = np.zeros((len(points), r), dtype=complex)
    for b in range(nb):
        potential += pot[index[b], b * r:(b + 1) * r]
    return potential, unfold_gradient(grad, index, sign, r)


def unfold_gradient(grad: np.ndarray, index: np.ndarray, sign: np.ndarray, r: int) -> np.ndarray:
    """The gradient (p, 3, r) at given points of the whole mesh's sources from the reference
    part's fields at the points closed under the reflections.

    Parameters
    ----------
    grad : ndarray (3, e, nb r) complex
        The gradient of the reference part's sources at the closed points, each block's
        sources in its own r columns.
    index : ndarray (nb, p) int
        Row of g_b p among the closed points (:func:`_closed_points`).
    sign : ndarray (nb, 3)
        The reflections' diagonals.
    r : int
        Problems.
    """
    gradient = np.zeros((index.shape[1], 3, r), dtype=complex)
    for b, s in enumerate(sign):
        gradient += s[None, :, None] * np.moveaxis(grad[:, index[b], b * r:(b + 1) * r], 0, 1)
    return gradient


def matching_rows(points: np.ndarray, candidates: np.ndarray, scale: float) -> np.ndarray | None:
    """Row of each point among ``candidates`` (within :data:`MATCH_TOLERANCE` of ``scale``
    [m]), or None when one is not among them."""
    from scipy.spatial import cKDTree

    dist, near = cKDTree(np.asarray(candidates, dtype=float)).query(
        points, distance_upper_bound=MATCH_TOLERANCE * scale)
    return np.asarray(near, dtype=int) if np.all(np.isfinite(dist)) else None


def direct_fields(green, sigma: np.ndarray, points: np.ndarray, mesh, gf: dict
                  ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`green_fields` by the Green function of every panel of the merged mesh (no
    symmetry); the same arguments and results."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    merged = mesh.merged() if hasattr(mesh, "merged") else mesh
    potential = np.empty((len(points), sigma.shape[1]), dtype=complex)
    gradient = np.empty((len(points), 3, sigma.shape[1]), dtype=complex)
    for start in range(0, len(points), CHUNK):
        stop = min(start + CHUNK, len(points))
        S, G = green.evaluate(points[start:stop], merged, early_dot_product=False,
                              diagonal_term_in_double_layer=False, **gf)
        potential[start:stop] = np.asarray(S) @ sigma
        gradient[start:stop] = np.moveaxis(np.asarray(G) @ sigma, 0, 1)
    return potential, gradient


def kochin_functions(results: list, theta: np.ndarray) -> np.ndarray:
    """Capytaine's Kochin function (``capytaine.post_pro.kochin.compute_kochin``, about the
    origin) of problems of one frequency and body, all at once.

    H(theta) = (1 / 4 pi) sum_j sigma_j A_j f(z_j) exp(-i k (x_j cos theta + y_j sin theta)),
    f = cosh(k (z + h)) / cosh(k h) for 0 <= kh < 20, exp(k z) otherwise (panel centres).

    Parameters
    ----------
    results : list
        Solved problems with their sources, all at one frequency and on one body.
    theta : ndarray (nt,)
        Directions [rad].

    Returns
    -------
    ndarray (r, nt) complex
    """
    first = results[0]
    mesh = first.body.mesh_including_lid
    k, h = float(first.wavenumber), float(first.water_depth)
    centres = np.asarray(mesh.faces_centers)
    along = centres[:, 0:2] @ np.array([np.cos(theta), np.sin(theta)])                 # (faces, nt)
    if 0 <= k * h < 20:
        depth = np.cosh(k * (centres[:, 2] + h)) / np.cosh(k * h)
    else:
        depth = np.exp(k * centres[:, 2])
    weights = depth * np.exp(-1j * k * along.T) * np.asarray(mesh.faces_areas)           # (nt, faces)
    sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)                 # (faces, r)
    return (weights @ sigma).T / (4 * np.pi)

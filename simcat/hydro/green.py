"""Capytaine's solver with a repeatable finite-depth Green function, without a leak.

Capytaine's finite-depth Green function (``Delhommeau``) approximates part of its integrand by
a sum of exponentials, fitted by Prony's method for each dimensionless wavenumber kh
(:mod:`capytaine.tools.prony_decomposition`). Its Python implementation stretches the fitting
interval by a random factor (1 + 0.01 u, u uniform in [0, 1)), drawn from a module-level
generator seeded from the operating system, so that a retry does not hit the singular point
kh again. Two fresh runs of the same finite-depth case then differ by ~1e-6 (relative), and
so do the radiation fits built on them. :class:`SeededDelhommeau` resets that generator to a
fixed seed before each decomposition is computed: the retries still move the interval (each
draw of the stream differs), but the same kh gives the same decomposition in every process,
in whatever order the frequencies are solved.

:class:`LeakFreeEngine`: Capytaine 3.0's ``NestedBlockCirculantMatrix.to_BlockCirculantMatrix``
(the matrices of a mesh with two planes of symmetry) is an ``lru_cache`` of up to 128 calls,
which keeps every frequency's S and K alive (measured on the twin barges, 976 panels: +23 MB a
frequency, 2.3 GB over 102). The engine clears that cache whenever it builds a frequency's
matrices (the previous ones are dropped then); the numbers are unchanged.
"""

from __future__ import annotations

import threading

import numpy as np
from capytaine import BEMSolver
from capytaine.bem.engines import DefaultMatrixEngine
from capytaine.green_functions.delhommeau import Delhommeau
from capytaine.tools import prony_decomposition

PRONY_SEED = 27
"""Seed of the Prony decomposition's interval jitter (any fixed value: it only has to be the
same from run to run)."""

_LOCK = threading.Lock()


class SeededDelhommeau(Delhommeau):
    """Capytaine's ``Delhommeau`` Green function whose finite-depth Prony decomposition is
    repeatable (module docstring); otherwise the same, with the same parameters.

    With ``keep_gradient`` set, a build of a mesh's matrices (K of the indirect method) is made
    from the gradient's three components, K = n . G (bit for bit the Fortran's own dot product),
    and G is kept in ``kept`` with the build's collocation points, source panel centres and
    Green parameters (:mod:`simcat.hydro.hull_gradient`; at most
    :data:`simcat.hydro.hull_gradient.KEEP_GRADIENT_BYTES`).
    """

    keep_gradient: bool = False
    kept: tuple | None = None

    def evaluate(self, mesh1, mesh2, *, early_dot_product: bool = True, adjoint_double_layer: bool = True,
                 **params):
        """Capytaine's ``Delhommeau.evaluate``; with ``keep_gradient``, K from the kept gradient.

        Parameters
        ----------
        mesh1, mesh2, early_dot_product, adjoint_double_layer, params
            As Capytaine's (``free_surface``, ``water_depth`` [m], ``wavenumber`` [rad/m],
            ``diagonal_term_in_double_layer``).

        Returns
        -------
        tuple
            S and K (or the gradient, ``early_dot_product=False``) as Capytaine's.
        """
        from .hull_gradient import KEEP_GRADIENT_BYTES

        keep = (self.keep_gradient and early_dot_product and adjoint_double_layer
                and hasattr(mesh1, "faces_normals") and hasattr(mesh2, "faces_centers")
                and 48 * int(mesh1.nb_faces) * int(mesh2.nb_faces) <= KEEP_GRADIENT_BYTES)
        if not keep:
            return super().evaluate(mesh1, mesh2, early_dot_product=early_dot_product,
                                    adjoint_double_layer=adjoint_double_layer, **params)
        S, G = super().evaluate(mesh1, mesh2, early_dot_product=False, adjoint_double_layer=True, **params)
        K = np.einsum("kij,ik->ij", G, np.asarray(mesh1.faces_normals))
        self.kept = (np.asarray(mesh1.faces_centers), np.asarray(mesh2.faces_centers), dict(params), G)
        return S, K

    def find_best_exponential_decomposition(self, dimensionless_wavenumber: float, *,
                                            method: str | None = None) -> np.ndarray:
        """Capytaine's decomposition for kh (cached there), its random draws from a generator
        reset to :data:`PRONY_SEED` first.

        Parameters
        ----------
        dimensionless_wavenumber : float
            kh [-].
        method : {"python", "fortran"}, optional
            Capytaine's implementation (default: the Green function's own).

        Returns
        -------
        ndarray (2, n_exp)
            The growth rates and amplitudes of the exponentials.
        """
        with _LOCK:   # the generator is module state: one decomposition at a time
            prony_decomposition.RNG = np.random.default_rng(PRONY_SEED)
            return super().find_best_exponential_decomposition(dimensionless_wavenumber, method=method)


class LeakFreeEngine(DefaultMatrixEngine):
    """Capytaine's default engine (matrices cached for one frequency, LU solver) that keeps no
    earlier frequency's nested block-circulant matrices (module docstring)."""

    def _build_matrices_with_symmetries(self, *args: object, **kwargs: object) -> tuple:
        from capytaine.tools import block_circulant_matrices

        nested = getattr(block_circulant_matrices, "NestedBlockCirculantMatrix", None)
        clear = getattr(getattr(nested, "to_BlockCirculantMatrix", None), "cache_clear", None)
        if clear is not None:
            clear()
        return super()._build_matrices_with_symmetries(*args, **kwargs)


class SharedBlockEngine(LeakFreeEngine):
    """:class:`LeakFreeEngine` that hands a registered target mesh the leading blocks of its
    source mesh's matrices, built at the same frequency just before (module docstring).

    ``share(target, source, blocks)`` registers the pair (Capytaine meshes, as the problems'
    bodies hold them in ``mesh_including_lid``; the caller has checked that the target is a
    translate of the source's reference half, :func:`simcat.hydro.shared.leading_blocks`).
    A target asked for at other conditions than the source's last build is built as usual.

    Attributes
    ----------
    shared_builds : int
        Target matrices taken from a source's build.
    own_builds : int
        Matrices evaluated by the Green function.
    """

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)
        self._targets: dict[int, tuple[object, object, int]] = {}
        self._sources: set[int] = set()
        self._built: tuple | None = None     # (source mesh, gf params, S, K) before K's LU
        self._target_cache: tuple | None = None   # (target mesh, gf params, S, K or its LU)
        self.shared_builds = 0
        self.own_builds = 0

    def share(self, target: object, source: object, blocks: int) -> None:
        """Take ``target``'s matrices from the first ``blocks`` blocks of ``source``'s."""
        self._targets[id(target)] = (target, source, blocks)
        self._sources.add(id(source))

    def _build_matrices_with_symmetries(self, *args: object, **gf_params: object) -> tuple:
        S, K = super()._build_matrices_with_symmetries(*args, **gf_params)
        self.own_builds += 1
        if len(args) == 2 and args[0] is args[1] and id(args[0]) in self._sources:
            self._built = (args[0], gf_params, S, K)
        return S, K

    def build_matrices(self, mesh1: object, mesh2: object, **gf_params: object) -> tuple:
        """Capytaine's ``build_matrices``; a registered target's from its source's last build."""
        entry = self._targets.get(id(mesh1)) if mesh1 is mesh2 else None
        if entry is not None and entry[0] is mesh1:
            cached = self._target_cache
            if cached is not None and cached[0] is mesh1 and cached[1] == gf_params:
                return cached[2], cached[3]
            built = self._built
            if built is not None and built[0] is entry[1] and built[1] == gf_params:
                S, K = (_leading(m, entry[2]) for m in built[2:])
                self._target_cache = (mesh1, dict(gf_params), S, K)
                self.shared_builds += 1
                return S, K
        return super().build_matrices(mesh1, mesh2, **gf_params)

    def linear_solver(self, A: object, b: np.ndarray) -> np.ndarray:
        """Capytaine's LU solve; a target's K factorised once per frequency (as Capytaine's own
        cached matrices are)."""
        cached = self._target_cache
        if cached is not None and A is cached[3]:
            from capytaine.tools.block_circulant_matrices import has_been_lu_decomposed, lu_decompose

            if not has_been_lu_decomposed(A):
                A = lu_decompose(A)
                self._target_cache = (*cached[:3], A)
            return A.solve(b)  # type: ignore[attr-defined]
        return super().linear_solver(A, b)


def _leading(matrix: object, blocks: int) -> object:
    """The first ``blocks`` blocks of a block-circulant matrix's first column, as the matrix
    Capytaine builds for the mesh of those blocks (a dense one for one block)."""
    from capytaine.tools.block_circulant_matrices import BlockCirculantMatrix, NestedBlockCirculantMatrix

    first = np.asarray(matrix.blocks)[:blocks]  # type: ignore[attr-defined]
    if blocks == 1:
        return np.ascontiguousarray(first[0])
    return NestedBlockCirculantMatrix(first) if blocks == 4 else BlockCirculantMatrix(first)


def bem_solver(*, method: str = "indirect", shared: bool = False) -> BEMSolver:
    """A Capytaine ``BEMSolver`` on :class:`SeededDelhommeau` and :class:`LeakFreeEngine`: a
    fresh run of a finite-depth case repeats the previous one bit for bit (on one machine, with
    the same threads), and the memory does not grow with the number of frequencies.

    Parameters
    ----------
    method : {"indirect", "direct"}
        Capytaine's boundary integral equation.
    shared : bool
        On a :class:`SharedBlockEngine` (:mod:`simcat.hydro.shared`).
    """
    engine = (SharedBlockEngine if shared else LeakFreeEngine)(green_function=SeededDelhommeau())
    return BEMSolver(engine=engine, method=method)

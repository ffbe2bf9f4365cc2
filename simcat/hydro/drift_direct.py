"""The mean drift of a configuration solved by the gap lid / wave probe path
(:mod:`simcat.hydro.gaplid`), and the gap lid's own terms in it.

The lid / probe path solves by the indirect method (Capytaine's matrices, the lid rows changed
for eps), so it has the source strengths the drift operator needs on the hull panels *and* on the
lid panels (:attr:`simcat.hydro.gaplid.DirectSolution.sources`). :func:`direct_drift` hands them
to :func:`simcat.hydro.drift.drift_operator` as Capytaine results of a body whose ``lid_mesh`` is
the gap lid, so that every panel field (hull velocities, waterline potential, the control
surfaces' fields, the Kochin functions) includes the lid's sources. At eps = 0 the lid's sources
are zero (its rows read sigma_L = 0) and the drift is the case's without a lid. Probes only
sample the elevation after the solve: they change nothing here.

What each method measures with a lid of eps > 0. The lid is the free-surface condition
phi_z = nu (1 + i eps w) phi on the gap (w its taper), the same as a surface pressure

    p_s = eps w rho omega phi     on the lid (z = zeta),

the lid's dissipation (the dynamic condition g zeta + phi_t + p_s / rho = 0 with the kinematic one
gives it). So:

- the **pressure integration** on a hull is the force on that hull (its first-order field comes
  with the lid; the free surface at the hull's wall is taken at zero pressure, which leaves out
  (rho g / 4) eps^2 w^2 |zeta|^2 per metre of waterline next to the lid: 0.25 % of the
  waterline term at eps = 0.05);
- the **far field** (Maruo's momentum flux at infinity) is the force on everything inside,
  hulls *and* lid: sum of the hulls' forces = far field + L, with L = <int_lid p_s grad zeta dA>
  the mean horizontal force of the lid's surface pressure on the fluid (and its yaw moment
  <int p_s (x zeta_y - y zeta_x) dA> about the global z axis). simcat stores the far field with
  L added (:attr:`simcat.hydro.drift.DriftOperator.lid_force`), the hulls' total, comparable
  with the sum of the per-body drifts;
- the **control surface** of a body is the force on what its box encloses: the hull and the lid
  panels inside the box. Its surge, sway and yaw get the same L over those panels added (the
  hull's force); its heave, roll and pitch are NaN for a body whose box holds lid panels with
  eps > 0 (the lid is a linear model: its mean second-order pressure on the free surface inside
  the box is not defined), so ``rao/mean_drift`` takes the pressure integration there.

L is evaluated on the lid panels: p_s and zeta from the panels' potential, the gradient of zeta
by finite differences on each lid rectangle's grid of panel centres (second order inside, one
sided at its edges).
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import Any

import numpy as np

from .drift import DriftOperator, drift_operator

log = logging.getLogger(__name__)

LID_NAN_REASON = ("heave, roll and pitch by control surface are NaN for a body whose control surface "
                  "encloses gap-lid panels with eps > 0 (the lid's mean second-order pressure is not "
                  "defined); the pressure integration gives them")
"""Why a body's vertical control-surface drift is NaN with a dissipative gap lid."""


def drift_body(body: Any, lid_mesh: Any | None) -> Any:
    """The Capytaine body of the drift: the hull mesh and DOFs of ``body`` with the gap lid's
    Capytaine mesh as its ``lid_mesh`` (so ``mesh_including_lid`` is hull panels then lid panels,
    the order of :attr:`simcat.hydro.gaplid.DirectSolution.sources`)."""
    import capytaine as cpt

    return cpt.FloatingBody(mesh=body.mesh, dofs=body.dofs, lid_mesh=lid_mesh, name="simcat")


def direct_results(body: Any, omega: np.ndarray, heading: np.ndarray, sources: list[np.ndarray],
                   potential: list[np.ndarray], *, water_depth: float, rho: float, g: float) -> list:
    """Capytaine results (radiation of every DOF, diffraction of every heading, each frequency)
    holding the direct path's panel fields of one eps.

    Parameters
    ----------
    body : capytaine FloatingBody
        From :func:`drift_body`.
    omega : ndarray (nw,)
        [rad/s].
    heading : ndarray (nb,)
        [rad].
    sources, potential : list of ndarray (n_hull + n_lid, n_dof + nb) complex
        One a frequency (:attr:`simcat.hydro.gaplid.DirectSolution.sources`, ``potential``).
    water_depth, rho, g : float
        [m], [kg/m^3], [m/s^2].
    """
    import capytaine as cpt
    from capytaine.bem.problems_and_results import DiffractionResult, RadiationResult

    centres = np.asarray(body.mesh_including_lid.faces_centers)
    if len(centres) != sources[0].shape[0]:
        raise RuntimeError("the drift body's panels do not match the direct solve's")
    dofs = list(body.dofs)
    common = dict(body=body, water_depth=water_depth, rho=rho, g=g)
    out: list = []
    for k, w in enumerate(omega):
        for j, d in enumerate(dofs):
            pb = cpt.RadiationProblem(**common, radiating_dof=d, omega=float(w))
            out.append(RadiationResult(pb, sources=sources[k][:, j], potential=potential[k][:, j]))
        for m, b in enumerate(heading):
            pb = cpt.DiffractionProblem(**common, wave_direction=float(b), omega=float(w))
            col = len(dofs) + m
            out.append(DiffractionResult(pb, sources=sources[k][:, col], potential=potential[k][:, col]))
    return out


def direct_drift(solver: Any, body: Any, lid: Any | None, epsilon: float, fields: list[tuple[np.ndarray, np.ndarray]],
                 *, omega: np.ndarray, heading: np.ndarray, reference_points: np.ndarray,
                 water_depth: float, rho: float, g: float, qtf_strip: float | None = None
                 ) -> tuple[DriftOperator, Any]:
    """The drift operator (and the own QTF's, with ``qtf_strip``) of one eps of the lid / probe
    path.

    Parameters
    ----------
    solver : capytaine BEMSolver
        Its Green function evaluates the panel fields.
    body : capytaine FloatingBody
        The configuration's hulls and DOFs (no lid).
    lid : GapLid or None
        :func:`simcat.hydro.gaplid.configuration_lid` (None: probes only).
    epsilon : float
        The lid's eps [-].
    fields : list of (sources, potential)
        One a frequency, this eps (:attr:`simcat.hydro.gaplid.DirectSolution.sources`).
    omega, heading : ndarray
        [rad/s], [rad].
    reference_points : ndarray (N, 3)
        Each body's reference point, global frame [m].
    water_depth, rho, g : float
    qtf_strip : float, optional
        Build :func:`simcat.hydro.qtf.qtf_operator` too [rad/s].

    Returns
    -------
    DriftOperator, QTFOperator or None
    """
    n_hull = int(body.mesh.nb_faces)
    dissipative = lid is not None and epsilon > 0
    if not dissipative:
        # eps = 0: the lid's rows read sigma_L = 0, the lid carries no source; without its panels
        # the fields are the same, and no field point of the drift lies on a lid panel
        fields = [(src[:n_hull], pot[:n_hull]) for src, pot in fields]
    lid_mesh = lid.mesh.to_capytaine(name="gap_lid") if lid is not None and dissipative else None
    dbody = drift_body(body, lid_mesh)
    results = direct_results(dbody, omega, heading, [f[0] for f in fields], [f[1] for f in fields],
                             water_depth=water_depth, rho=rho, g=g)
    op = drift_operator(solver, results, omega=omega, heading=heading, reference_points=reference_points,
                        rho=rho, g=g)
    if dissipative:
        op = with_lid_terms(op, lid, epsilon, [f[1][n_hull:] for f in fields], omega=omega, heading=heading,
                            reference_points=reference_points, water_depth=water_depth, rho=rho, g=g)
    qtf = None
    if qtf_strip is not None:
        from .qtf import qtf_operator

        qtf = qtf_operator(solver, results, omega=omega, heading=heading, strip=qtf_strip,
                           reference_points=reference_points, rho=rho, g=g)
    return op, qtf


def lid_gradient(centres: np.ndarray, rectangles: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Finite-difference matrices (n, n) of d/dx and d/dy of values at the lid's panel centres
    (each rectangle's centres form a grid; second order inside, one sided at the edges).

    Raises
    ------
    RuntimeError
        When a rectangle's panel centres are not a grid.
    """
    n = len(centres)
    dx, dy = np.zeros((n, n)), np.zeros((n, n))
    for x0, x1, y0, y1 in rectangles:
        tol = 1e-9 * max(1.0, abs(x1 - x0), abs(y1 - y0))
        idx = np.flatnonzero((centres[:, 0] > x0 - tol) & (centres[:, 0] < x1 + tol)
                             & (centres[:, 1] > y0 - tol) & (centres[:, 1] < y1 + tol))
        cx, cy = np.round(centres[idx, 0], 9), np.round(centres[idx, 1], 9)
        xs, ys = np.unique(cx), np.unique(cy)
        if len(xs) * len(ys) != len(idx):
            raise RuntimeError("the gap lid's panel centres are not a grid on each rectangle")
        grid = np.empty((len(xs), len(ys)), dtype=int)
        grid[np.searchsorted(xs, cx), np.searchsorted(ys, cy)] = idx
        d1x, d1y = _derivative(xs), _derivative(ys)
        for j in range(len(ys)):
            dx[np.ix_(grid[:, j], grid[:, j])] = d1x
        for i in range(len(xs)):
            dy[np.ix_(grid[i], grid[i])] = d1y
    return dx, dy


def _derivative(x: np.ndarray) -> np.ndarray:
    """d/dx (m, m) on the nodes ``x`` (numpy's gradient: second order, one sided at the ends)."""
    if len(x) < 2:
        return np.zeros((len(x), len(x)))
    return np.asarray(np.gradient(np.eye(len(x)), x, axis=0, edge_order=2 if len(x) > 2 else 1))


def lid_force_forms(P: np.ndarray, centres: np.ndarray, areas: np.ndarray, eps_w: np.ndarray,
                    grad: tuple[np.ndarray, np.ndarray], point: np.ndarray, *, omega: float,
                    rho: float, g: float) -> np.ndarray:
    """Q (3, n+1, n+1): the lid's mean horizontal force on the fluid and its yaw moment about
    ``point``, <int p_s (zeta_x, zeta_y, (x - x0) zeta_y - (y - y0) zeta_x) dA> over the panels
    given, as Hermitian forms in x = [1, X].

    Parameters
    ----------
    P : ndarray (p, n+1) complex
        Total potential on the lid panels per column of x (the wave: incident + diffracted).
    centres, areas : ndarray (p, 3), (p,)
    eps_w : ndarray (p,)
        eps times the taper on each panel.
    grad : (ndarray, ndarray)
        :func:`lid_gradient` of these panels.
    point : ndarray (3,)
        [m].
    omega, rho, g : float
    """
    zeta = (1j * omega / g) * (1.0 + 1j * eps_w)[:, None] * P          # kinematic condition on the lid
    p_s = (rho * omega * eps_w)[:, None] * P                            # the lid's surface pressure
    zx, zy = grad[0] @ zeta, grad[1] @ zeta
    arm = centres - point
    moment = arm[:, 0, None] * zy - arm[:, 1, None] * zx
    q = np.stack([0.5 * np.einsum("p,pa,pc->ac", areas, z.conj(), p_s) for z in (zx, zy, moment)])
    return 0.5 * (q + np.conj(np.swapaxes(q, 1, 2)))


def with_lid_terms(op: DriftOperator, lid: Any, epsilon: float, lid_potential: list[np.ndarray], *,
                   omega: np.ndarray, heading: np.ndarray, reference_points: np.ndarray,
                   water_depth: float, rho: float, g: float) -> DriftOperator:
    """``op`` with the lid's force of eps > 0 (module docstring): L added to each control
    surface's surge, sway and yaw over the lid panels its box holds, heave, roll and pitch NaN
    there, and :attr:`DriftOperator.lid_force` (all the lid, yaw about the global z axis).

    Parameters
    ----------
    lid_potential : list of ndarray (n_lid, n_dof + nb) complex
        The disturbance potential on the lid panels, one a frequency.
    """
    from .gaplid import _airy

    cpt_lid = lid.mesh.to_capytaine(name="gap_lid")
    centres, areas = np.asarray(cpt_lid.faces_centers), np.asarray(cpt_lid.faces_areas)
    eps_w = epsilon * np.asarray(lid.weight, dtype=float)
    grad = lid_gradient(centres, lid.rectangles)
    nb, nw, n = len(heading), len(omega), op.quadratic.shape[2]
    inside = [None if e is None else (centres[:, 0] >= e[0]) & (centres[:, 0] <= e[1])
              & (centres[:, 1] >= e[2]) & (centres[:, 1] <= e[3]) for e in op.control_extents]
    total = np.zeros((nb, nw, 3, n + 1, n + 1), dtype=complex)
    cs = None if op.control_surface is None else op.control_surface.copy()
    for k, w in enumerate(omega):
        kk = float(op.wavenumber[k])
        for m, b in enumerate(heading):
            phi_i = _airy(centres, kk, float(w), float(b), water_depth, g)[0]
            P = np.concatenate([(lid_potential[k][:, n + m] + phi_i)[:, None], lid_potential[k][:, :n]], axis=1)
            total[m, k] = lid_force_forms(P, centres, areas, eps_w, grad, np.zeros(3), omega=float(w),
                                          rho=rho, g=g)
            if cs is None:
                continue
            for body, mask in enumerate(inside):
                if mask is None or not np.any(mask & (eps_w > 0)):
                    continue
                part = _masked_forms(P, centres, areas, eps_w, grad, mask, reference_points[body],
                                     omega=float(w), rho=rho, g=g)
                rows = [6 * body, 6 * body + 1, 6 * body + 5]
                cs[m, k, rows] += part
                cs[m, k, 6 * body + 2:6 * body + 5] = np.nan
    for body, mask in enumerate(inside):
        if mask is not None and np.any(mask & (eps_w > 0)):
            log.info("drift of body %d by control surface with the gap lid (eps %g): %s", body, epsilon,
                     LID_NAN_REASON)
    return replace(op, control_surface=cs, lid_force=total)


def _masked_forms(P: np.ndarray, centres: np.ndarray, areas: np.ndarray, eps_w: np.ndarray,
                  grad: tuple[np.ndarray, np.ndarray], mask: np.ndarray, point: np.ndarray, *,
                  omega: float, rho: float, g: float) -> np.ndarray:
    """:func:`lid_force_forms` over the panels of ``mask`` only (the gradient from all panels)."""
    a = np.where(mask, areas, 0.0)
    return lid_force_forms(P, centres, a, eps_w, grad, point, omega=omega, rho=rho, g=g)

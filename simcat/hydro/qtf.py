"""Difference-frequency QTF from simcat's own BEM: the quadratic (first-order products) part.

The mean drift (:mod:`simcat.hydro.drift`) is a Hermitian form in x = [1, X] at one frequency.
Its terms (Pinkster's I-IV and the hydrostatic second-order terms V) are time averages of
products a(t) b(t) of two first-order quantities. Take a bichromatic wave of unit amplitudes at
omega_i and omega_j: the part of a(t) b(t) at the difference frequency, written as the QTF's
F(t) = Re sum_i sum_j A_i conj(A_j) T_ij exp(-i (omega_i - omega_j) t) (the double sum over both
orders, T_ji = conj(T_ij); :mod:`simcat.timedomain.drift`), is

    T_ij  <-  (a_i conj(b_j) + conj(a_j) b_i) / 4,

which at i = j is the mean drift's Re(a conj(b)) / 2. Every factor carries its own frequency
(the i omega of the pressure, the free-surface elevation and the acceleration). With y_i =
[1, X(omega_i)] and M(c, p) the form of the mean drift's terms with the conjugated factor at
omega_c and the plain one at omega_p (not made Hermitian),

    T_ij = y_j^H B_ij y_i,   B_ij = (M(j, i) + M(i, j)^H) / 2 + V,

so B_ii is the mean drift's Q (checked to 1e-6 in ``tests/test_qtf_own.py``) and B_ji =
B_ij^H makes T Hermitian. :func:`qtf_operator` builds B for every pair in a strip
0 <= omega_i - omega_j <= strip, per heading and DOF, from the panel fields of the solved
problems (:func:`simcat.hydro.drift._fields`, the same evaluation as the mean drift's);
:func:`qtf_matrix` gives T for any RAOs (with connectors, moorings), as
:func:`simcat.hydro.drift.mean_drift` does for the diagonal.

**Left out: the second-order potential.** The force of the second-order (difference-frequency)
potential is not computed here. It is zero on the diagonal (its pressure is i mu rho phi2 at
mu = omega_i - omega_j) and grows with mu. Its parts are the incident wave's phi2I (not zero in
deep water for the difference frequency; only the sum-frequency one vanishes there) with its
diffraction, the free-surface forcing integral, and the moving bodies' second-order body
condition. ``validation/qtf_second_order.py`` computes the first two on the twin barges at the
gap modes by the indirect method and bounds the free-surface integral's tail; docs/drift.md
gives the figures (in sway and roll a few per cent of the quadratic part up to 0.1 rad/s and
4.5-14 % at 0.15 rad/s, in heave 6-20 %, mostly phi2I): keep the strip narrow.

**The diagonal.** The forms are the pressure integration's, so their own diagonal is that
method's mean drift. ``qtf_matrix(..., diagonal=D)`` shifts every pair by Newman's form
(d_i + d_j) / 2 of d = D - T_ii, so that the diagonal is D (the model's ``rao/mean_drift``,
the control surface where a body has one) while T_ij - (T_ii + T_jj) / 2, what Newman's
approximation misses, is unchanged; the time domain and the export pass it.

The per-mode terms are those of :func:`simcat.hydro.drift._pinkster`, written here once more in
their two-frequency form; ``tests/test_qtf_own.py`` checks that the diagonal is that function's
form, so a change of one without the other fails there.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .drift import (
    _LEVI,
    _displacement,
    _fields,
    _owner_and_reference,
    _static_quadratic,
    _waterline,
)

log = logging.getLogger(__name__)

QTF_FORMAT = 1
"""Version of the stored QTF operator; part of the BEM key when ``[hydrodynamics] qtf`` is set."""


@dataclass(frozen=True)
class QTFOperator:
    """The quadratic part of the difference-frequency QTF as bilinear forms in y = [1, X].

    Attributes
    ----------
    omega : ndarray (nw,)
        [rad/s], increasing (the BEM's frequencies).
    heading : ndarray (nb,)
        [rad].
    strip : float
        Largest omega_i - omega_j of the pairs [rad/s].
    bilinear : ndarray (nb, nw, nd, n, n + 1, n + 1) complex
        B(omega_i, omega_(i-d)) per heading, DOF: T_ij = y_j^H B y_i [N/m^2, N m/m^2] with
        j = i - d; zero for the pairs outside the strip (:func:`strip_pairs`).
    """

    omega: np.ndarray
    heading: np.ndarray
    strip: float
    bilinear: np.ndarray


def strip_pairs(omega: np.ndarray, strip: float) -> np.ndarray:
    """Mask (nw, nd) of the pairs (i, i - d) with 0 <= omega_i - omega_(i-d) <= ``strip``.

    Parameters
    ----------
    omega : ndarray (nw,)
        [rad/s], increasing.
    strip : float
        [rad/s].
    """
    omega = np.asarray(omega, dtype=float)
    nw = len(omega)
    i = np.arange(nw)[:, None]
    d = np.arange(nw)[None, :]
    j = i - d
    diff = omega[i] - omega[np.clip(j, 0, None)]
    ok = (j >= 0) & (diff <= strip * (1 + 1e-12) + 1e-15)
    nd = int(np.max(np.nonzero(ok.any(axis=0))[0])) + 1
    return ok[:, :nd]


@dataclass(frozen=True)
class _Geometry:
    owner: np.ndarray
    wl_owner: np.ndarray
    gen_normal: np.ndarray
    wl_normal: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    wl_len: np.ndarray
    xi: np.ndarray
    xi_wl: np.ndarray


def pair_form(c: tuple, p: tuple, geo: _Geometry, *, rho: float, g: float) -> np.ndarray:
    """M(c, p) (n, n + 1, n + 1): the mean drift's terms I-IV with the conjugated factor at
    omega_c and the plain factor at omega_p, not made Hermitian.

    Parameters
    ----------
    c, p : tuple
        (P (p, n+1), V (p, 3, n+1), W (w, n+1), omega [rad/s]): potential and velocity at the
        hull panel centres and potential at the waterline points, column 0 the wave
        (incident + diffracted), then per unit motion of each DOF.
    geo : _Geometry
    rho, g : float
        [kg/m^3], [m/s^2].
    """
    (Pc, Vc, Wc, wc), (_, Vp, Wp, wp) = c, p
    n = Pc.shape[1] - 1
    Q = np.zeros((n, n + 1, n + 1), dtype=complex)
    zeta_c = (1j * wc / g) * Wc - geo.xi_wl[:, 2, :]
    zeta_p = (1j * wp / g) * Wp - geo.xi_wl[:, 2, :]
    pressure_c = 1j * wc * rho * Pc - rho * g * geo.xi[:, 2, :]
    accel_c = -1j * wc * Vc
    for b in range(n // 6):
        on, wl = geo.owner == b, geo.wl_owner == b
        s = slice(6 * b, 6 * b + 6)
        Q[s] += -(rho * g / 4) * np.einsum("w,wi,wa,wc->iac", geo.wl_len[wl], geo.wl_normal[wl],
                                           zeta_c[wl].conj(), zeta_p[wl])
        an = (geo.areas[on], geo.gen_normal[on])
        Q[s] += (rho / 4) * np.einsum("p,pi,pka,pkc->iac", *an, Vc[on].conj(), Vp[on])
        Q[s] += (rho / 2) * np.einsum("p,pi,pka,pkc->iac", *an, accel_c[on].conj(), geo.xi[on])
        force = -np.einsum("p,pk,pa->ka", geo.areas[on], geo.normals[on], pressure_c[on])
        moment = -np.einsum("p,pk,pa->ka", geo.areas[on], geo.gen_normal[on, 3:], pressure_c[on])
        alpha = np.zeros((3, n + 1))
        trans = np.zeros((3, n + 1))
        for k in range(3):
            trans[k, 1 + 6 * b + k] = 1.0
            alpha[k, 1 + 6 * b + 3 + k] = 1.0
        Q[6 * b:6 * b + 3] += 0.5 * np.einsum("ijk,ka,jc->iac", _LEVI, force.conj(), alpha)
        Q[6 * b + 3:6 * b + 6] += 0.5 * (np.einsum("ijk,ka,jc->iac", _LEVI, moment.conj(), alpha)
                                         + np.einsum("ijk,ka,jc->iac", _LEVI, force.conj(), trans))
    return Q


def _geometry(body, reference_points: np.ndarray):
    """The hull's panels, waterline and rigid-body displacements, as the mean drift takes them."""
    owner, names = _owner_and_reference(body)
    n = len(body.dofs)
    if n != 6 * len(names):
        raise ValueError(f"the QTF needs six rigid DOFs per body (got {n} DOFs for {len(names)} bodies)")
    mesh = body.mesh
    plain = mesh.merged() if hasattr(mesh, "merged") else mesh
    centres = np.asarray(plain.faces_centers)
    normals, areas = np.asarray(plain.faces_normals), np.asarray(plain.faces_areas)
    wl_face, wl_mid, wl_len = _waterline(mesh)
    refs = np.asarray(reference_points, dtype=float)
    arm = centres - refs[np.clip(owner, 0, None)]
    wl_arm = wl_mid - refs[np.clip(owner[wl_face], 0, None)]
    geo = _Geometry(owner=owner, wl_owner=owner[wl_face],
                    gen_normal=np.concatenate([normals, np.cross(arm, normals)], axis=1),
                    wl_normal=np.concatenate([normals[wl_face], np.cross(wl_arm, normals[wl_face])], axis=1),
                    normals=normals, areas=areas, wl_len=wl_len,
                    xi=_displacement(owner, arm, n), xi_wl=_displacement(owner[wl_face], wl_arm, n))
    return geo, (owner, arm, centres, normals, areas, wl_mid, n)


def _wave_fields(solver, results: list, omega: np.ndarray, heading: np.ndarray, wl_mid: np.ndarray,
                 centres: np.ndarray) -> list:
    """Per frequency, per heading: (P, V, W, omega) with column 0 the wave, then each DOF."""
    from capytaine.bem.airy_waves import airy_waves_potential, airy_waves_velocity

    body = results[0].body
    cpt_dofs = list(body.dofs)
    n = len(cpt_dofs)
    w_index = {float(w): i for i, w in enumerate(omega)}
    b_index = {float(b): i for i, b in enumerate(heading)}
    slots: dict[int, dict] = {}
    for res in results:
        if float(res.omega) not in w_index:
            continue
        slot = slots.setdefault(w_index[float(res.omega)], {"rad": {}, "dif": {}})
        if hasattr(res, "radiating_dof"):
            slot["rad"][res.radiating_dof] = res
        else:
            slot["dif"][b_index[float(res.wave_direction)]] = res
    out = []
    for k, w in enumerate(omega):
        found = slots.get(k)
        if found is None or len(found["rad"]) != n or len(found["dif"]) != len(heading):
            raise RuntimeError(f"QTF: missing problems at omega = {w} rad/s")
        slot = found
        rad = [slot["rad"][d] for d in cpt_dofs]
        dif = [slot["dif"][m] for m in range(len(heading))]
        phi, vel, phi_wl = _fields(solver, rad + dif, body.mesh, wl_mid, int(body.mesh.nb_faces))
        per_heading = []
        for m, r in enumerate(dif):
            inc_wl = airy_waves_potential(wl_mid, r) if len(wl_mid) else np.zeros(0, complex)
            P = np.concatenate([(phi[:, n + m] + airy_waves_potential(centres, r))[:, None], phi[:, :n]], axis=1)
            V = np.concatenate([(vel[:, :, n + m] + airy_waves_velocity(centres, r))[:, :, None],
                                vel[:, :, :n]], axis=2)
            W = np.concatenate([(phi_wl[:, n + m] + inc_wl)[:, None], phi_wl[:, :n]], axis=1)
            per_heading.append((P, V, W, float(w)))
        out.append(per_heading)
    return out


def qtf_operator(solver, results: list, *, omega: np.ndarray, heading: np.ndarray,
                 reference_points: np.ndarray, rho: float, g: float, strip: float) -> QTFOperator:
    """Build the :class:`QTFOperator` from solved Capytaine problems (with their sources).

    Parameters
    ----------
    solver : capytaine.BEMSolver
        The solver that solved ``results``.
    results : list
        Radiation problems of every DOF and diffraction problems of every heading at every
        frequency of ``omega`` (others ignored), indirect method, ``keep_details=True``.
    omega : ndarray (nw,)
        [rad/s], increasing.
    heading : ndarray (nb,)
        [rad].
    reference_points : ndarray (N, 3)
        Each body's reference point, global frame [m].
    rho, g : float
        [kg/m^3], [m/s^2].
    strip : float
        Largest omega_i - omega_j of the pairs [rad/s].

    Returns
    -------
    QTFOperator
    """
    omega = np.asarray(omega, dtype=float)
    geo, (owner, arm, centres, normals, areas, wl_mid, n) = _geometry(results[0].body, reference_points)
    static = _static_quadratic(owner, arm, centres[:, 2], normals, areas, n, rho=rho, g=g)
    fields = _wave_fields(solver, results, omega, heading, wl_mid, centres)
    pairs = strip_pairs(omega, strip)
    nw, nd = pairs.shape
    log.info("QTF: %d pairs in a strip of %g rad/s, %d headings", int(pairs.sum()), strip, len(heading))
    B = np.zeros((len(heading), nw, nd, n, n + 1, n + 1), dtype=complex)
    for i in range(nw):
        for d in np.nonzero(pairs[i])[0]:
            j = i - d
            for m in range(len(heading)):
                fi, fj = fields[i][m], fields[j][m]
                forward = pair_form(fj, fi, geo, rho=rho, g=g)
                back = forward if d == 0 else pair_form(fi, fj, geo, rho=rho, g=g)
                B[m, i, d] = 0.5 * (forward + np.conj(np.swapaxes(back, 1, 2))) + static
    return QTFOperator(omega=omega, heading=np.asarray(heading, dtype=float), strip=float(strip), bilinear=B)


def qtf_matrix(operator: QTFOperator, motion: np.ndarray, *, diagonal: np.ndarray | None = None) -> np.ndarray:
    """The difference-frequency QTF T(omega_i, omega_j) of the RAOs ``motion``.

    Parameters
    ----------
    operator : QTFOperator
    motion : ndarray (nb, nw, n) complex
        RAOs [m/m, rad/m] about each body's reference point, on ``operator.omega``.
    diagonal : ndarray (nb, nw, n) or None
        The mean drift the QTF's diagonal is to equal [N/m^2, N m/m^2] (``rao/mean_drift``:
        the control surface where a body has one). None keeps the pressure integration's own
        diagonal. Given, every pair in the strip is shifted by Newman's form of the difference,
        T_ij + (d_i + d_j) / 2 with d = ``diagonal`` - T_ii: the diagonal becomes ``diagonal``
        and what Newman's approximation misses, T_ij - (T_ii + T_jj) / 2, is unchanged.

    Returns
    -------
    ndarray (nb, nw, nw, n) complex
        T [N/m^2, N m/m^2] in simcat's time convention, Hermitian in (i, j): forces along the
        global axes, moments about each body's reference point; NaN outside the strip (the
        layout of ``HydroDB.qtf``, :func:`simcat.timedomain.drift.qtf_drift_force`).
    """
    nb, nw, n = motion.shape
    y = np.concatenate([np.ones((nb, nw, 1), dtype=complex), motion], axis=2)
    pairs = strip_pairs(operator.omega, operator.strip)
    T = np.full((nb, nw, nw, n), np.nan + 0j)
    for d in range(pairs.shape[1]):
        i = np.nonzero(pairs[:, d])[0]
        j = i - d
        t = np.einsum("bpa,bpnac,bpc->bpn", y[:, j].conj(), operator.bilinear[:, i, d], y[:, i])
        T[:, i, j] = t
        T[:, j, i] = t.conj()
    if diagonal is not None:
        T = _shift_diagonal(T, np.asarray(diagonal, dtype=float))
    return T


def _shift_diagonal(T: np.ndarray, diagonal: np.ndarray) -> np.ndarray:
    """T (nb, nw, nw, n) plus Newman's form (d_i + d_j) / 2 of d = ``diagonal`` - Re T_ii."""
    if diagonal.shape != (T.shape[0], T.shape[1], T.shape[3]):
        raise ValueError(f"the QTF's diagonal must have the shape (headings, frequencies, DOFs) "
                         f"{(T.shape[0], T.shape[1], T.shape[3])} (got {diagonal.shape})")
    d = diagonal - np.diagonal(T, axis1=1, axis2=2).real.transpose(0, 2, 1)
    d = np.where(np.isfinite(d), d, 0.0)           # a DOF the mean drift leaves NaN keeps its T
    return T + 0.5 * (d[:, :, None, :] + d[:, None, :, :])

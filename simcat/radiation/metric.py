"""The radiation fit's error as the motions see it (the ``"response"`` weighting).

"""

from __future__ import annotations

import numpy as np

from ..hydro.database import HydroDB


def response_metric(omega: np.ndarray, db: HydroDB, added_mass: np.ndarray, damping: np.ndarray,
                    system: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None, *,
                    floor: float = 0.05, load_floor: bool = False) -> np.ndarray:
    """W(omega) (nw, nr, ne): the relative motion (and load) errors an error of K^ causes.

    With H = [-omega^2 (M + A) - i omega B + C]^-1 (``system`` added) and the motions
    x_h = H F_h for each heading of the database (a unit force in each DOF instead when the
    database has no excitation), an error dK (symmetric) of the kernel
    K(i omega) changes them by dx = i omega H conj(dK) x; so |dx_hi| = |sum_e W_hi,e dK_e| with
    W_hi,e = -i omega conj(H_ij x_k + H_ik x_j) / s_hi over the upper-triangle entries
    e = (j, k) (one term when j = k). s_hi = max(|x_hi|, ``floor`` x the largest motion of its
    kind at that frequency and heading), translations and rotations times an arm (the largest
    distance of a body from the origin, >= 10 m) being one kind: the error of each significant
    motion relative to itself, of a small one relative to the large ones.

    With ``system``, its loads on the bodies, y = (-omega^2 M_s - i omega B_s + K_s) x (the
    connectors' and moorings' forces, reduced to the DOFs), are outputs too (nr = 2 nh n rather
    than nh n), scaled alike (forces and moments over the arm): a beam between two bodies
    carries their relative motion, which a small error of each motion can change much more.
    A load's s is max(|y_hi|, ``floor`` x the largest load of its kind).

    ``load_floor``: a load's s is also at least the load ``floor`` x the largest motion of its
    kind in every DOF would cause, floor x max_j |x_hj| a_j x sum_j |Z_s,ij| / a_j (a = the arm
    for rotations, else 1), so that a load vanishing with its motions (a roll damper's in head
    seas) is measured as its motion is, not against itself when it is the largest load there
    (that gave a reported motion error of 4069 % on cases/catamaran_tow.toml). The report of a
    peak-weighted fit uses it; the response-weighted fit keeps the default, which its objective
    and its target were measured with (the other floor stopped validate's two-box fit at 1.24 %
    motion error where this one reaches 0.70 %).
    """
    n = db.n_dof
    m = np.asarray(db.mass_matrix, float)
    c = np.asarray(db.hydrostatic_stiffness, float)
    b = np.zeros((n, n))
    if system is not None:
        m, b, c = m + system[0], b + system[1], c + system[2]
    w = np.asarray(omega, float)[:, None, None]
    z = -w**2 * (m + added_mass) - 1j * w * (b + damping) + c
    h = np.linalg.inv(z)                                          # (nw, n, n)
    force = db.excitation_force
    if force is None or np.shape(force)[0] == 0:    # no excitation: a unit force in each DOF
        force = np.broadcast_to(np.eye(n)[:, None, :], (n, len(omega), n))
    x = np.einsum("wij,hwj->whi", h, force)                       # (nw, nh, n)
    arm = max([10.0, *(float(np.linalg.norm(bd.reference_point)) for bd in db.bodies)])
    rot = np.array([nm.rsplit(".", 1)[-1] in ("roll", "pitch", "yaw") for nm in db.dof_names])
    size = np.abs(x) * np.where(rot, arm, 1.0)
    top = size.max(axis=2, keepdims=True)
    scale = np.maximum(size, floor * top).clip(1e-300) / np.where(rot, arm, 1.0)
    iu, ju = np.triu_indices(n)
    coef = h[:, None, :, iu] * x[:, :, None, ju]                  # H_ij x_k  (nw, nh, n, ne)
    off = iu != ju
    coef[..., off] += h[:, None, :, ju[off]] * x[:, :, None, iu[off]]
    sizes, coefs = [scale], [coef]
    if system is not None and np.any([np.any(mat) for mat in system]):
        zs = -w**2 * system[0] - 1j * w * system[1] + system[2]      # (nw, n, n)
        y = np.einsum("wij,whj->whi", zs, x)
        size = np.abs(y) / np.where(rot, arm, 1.0)
        floors = floor * size.max(axis=2, keepdims=True)
        if load_floor:
            # the load floor motions would cause: floor x the largest motion of its kind in each
            # DOF through the system's row (a load whose motions vanish by symmetry, a roll
            # damper's in head seas, is then measured against it, not against itself when it is
            # the largest load there)
            kind = np.where(rot, arm, 1.0)
            reach = (np.abs(zs) / kind).sum(axis=2) / kind                 # (nw, n) N/m
            floors = np.maximum(floors, floor * top * reach[:, None, :])
        sizes.append(np.maximum(size, floors).clip(1e-300) * np.where(rot, arm, 1.0))
        coefs.append(np.einsum("wij,whje->whie", zs, coef))
    coef = np.concatenate(coefs, axis=2)
    scale = np.concatenate(sizes, axis=2)
    out = -1j * np.asarray(omega, float)[:, None, None, None] * coef.conj() / scale[..., None]
    return out.reshape(len(omega), -1, len(iu))

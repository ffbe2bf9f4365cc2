"""The second-order potential's part of the difference-frequency QTF on the twin barges, bounded.

The own QTF (``simcat.hydro.qtf``) is the quadratic part only. This script computes the force of
the second-order difference-frequency potential phi2 at a few pairs near the gap modes by the
indirect (Haskind-type) method of Molin (1979) and Lee & Newman (WAMIT's theory manual,
chapter 9; Kim & Yue 1990 in the axisymmetric case), with the bodies held at their mean position
at second order (the second-order body condition of the moving barges is left out; the
first-order potential does hold their motions):

    F_k = -i mu rho  int_SB (phi2I n_k - psi_k dphi2I/dn) dS       (incident phi2I and its
                                                                     diffraction)
          + (i mu rho / g) int int_SF psi_k Q_D dS                  (free-surface forcing)

in simcat's convention: first-order fields Re(A phi e^(-i omega t)), the QTF's
F(t) = Re sum_i sum_j A_i conj(A_j) T_ij e^(-i mu t), mu = omega_i - omega_j > 0; n the hull's
normal into the fluid, n_k its generalised component (moments about barge1's reference point);
psi_k the radiation potential of unit velocity of mode k at the difference frequency mu (finite
depth, -mu^2 psi + g psi_z = 0 on z = 0, radiating). The free-surface forcing of the pair is the
difference-frequency part of -d/dt |grad phi|^2 + (1/g) phi_t d/dz (phi_tt + g phi_z) on z = 0:

    Q_ij = (i mu / 2) grad phi_i . conj(grad phi_j)
           + (1 / 4g) [a_i conj(b_j) + conj(a_j) b_i],   a = -i omega phi,  b = -omega^2 phi_z + g phi_zz

(phi the total first-order potential: incident, diffracted and radiated by the model's RAOs),
and Q_D = Q - Q_II takes out the incident-incident part, whose potential phi2I is known:
with the first-order waves deep (k h >= 12.8 here), Q_II = i mu omega_i omega_j e^(i K x.beta),
K = k_i - k_j, and phi2I = C cosh(K (z + h)) / cosh(K h) e^(i K x.beta) with
C = i mu omega_i omega_j / (g K tanh(K h) - mu^2) (347.8 m water: K h = 1.1-7.2 here, not deep).
Note: phi2I is not zero in deep water for the difference frequency (only the sum-frequency
one is); its pressure i mu rho phi2I vanishes with mu.

The free-surface integral is a midpoint sum over cells of at most ``CELL`` m in the disc
r <= ``R`` about the origin, the cells' sides on the hulls' walls (no strip along the hulls left
out); phi_zz by a one-sided second-order difference over z = 0, -dz, -2 dz of the solved
sources' field. Its tail beyond R is bounded: the ring integrand I(r) = dF/dr oscillates at
least at the rate kappa = |k_i - k_j| - k_mu (the slowest of the products' phases); with its
envelope a falling beyond R, |int_R^inf I dr| <= 2 sqrt(2) a(R) / kappa (the second mean value
theorem on the real and imaginary parts), a(R) the largest |I| over the last ``TAIL_WINDOW`` m.
The discretisation is measured by the disc r <= ``R_FINE`` on cells of ``FINE`` m against the
same disc on the coarse cells. The printed bound is |F_I + F_FS| + tail + |fine - coarse|.

Checks printed: the numerical Q_II from the incident field against the analytic one (the
difference formula and term b), and the sum's change with the margin and with R.

Setup: cases/catamaran_tow.toml, configuration twin (free floating, 5 % roll damping), 6 m
panels, beam sea; omega_j = 0.600 rad/s and omega_i = omega_j + mu, mu = 0.025, 0.05, 0.1,
0.15 rad/s (pairs across the gap modes, 0.575-0.700 rad/s), barge1 sway, heave and roll.

Run: PYTHONPATH=. python validation/qtf_second_order.py   (output in
validation/out/qtf_second_order.txt; the figures in validation/out/qtf_second_order.json)
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from conftest import shipped_case  # noqa: E402
from figures_out import write_figures  # noqa: E402

from simcat.conventions import wavenumber as dispersion  # noqa: E402
from simcat.freqdomain.solve import extra_damping, solve_rao  # noqa: E402
from simcat.hydro.bem import prepare_bem  # noqa: E402
from simcat.hydro.blocks import assemble_blocks, block_of, block_problems, solve_problems  # noqa: E402
from simcat.hydro.drift import _fields_at_points  # noqa: E402
from simcat.hydro.green import bem_solver  # noqa: E402
from simcat.hydro.qtf import qtf_matrix, qtf_operator  # noqa: E402

OMEGA_J = 0.600
MU = (0.025, 0.05, 0.1, 0.15)
MODES = {"sway": 1, "heave": 2, "roll": 3}          # barge1's DOFs
CELL = 3.0           # [m] free-surface cells (>= 30 a first-order wave), sides on the hulls' walls
FINE = 2.0           # [m] the finer cells of the discretisation check (within R_FINE)
R = 450.0            # [m] disc radius
R_FINE = 200.0       # [m]
HALF_LENGTH, HALF_BEAM, BARGE_Y = 45.72, 13.715, (34.215,)   # the shipped barges [m]
DZ = 0.25            # [m] vertical step of phi_zz
TAIL_WINDOW = 60.0   # [m]
BIN = 6.0            # [m] ring width of I(r)


def _cells(walls: list[float], cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres and widths on [-R, R] with cell boundaries on ``walls`` (widths <= ``cell``)."""
    edges = [-R] + sorted(walls) + [R]
    centres, widths = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        m = max(1, int(np.ceil((b - a) / cell - 1e-9)))
        w = (b - a) / m
        centres.append(a + w * (np.arange(m) + 0.5))
        widths.append(np.full(m, w))
    return np.concatenate(centres), np.concatenate(widths)


def grid(cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Free-surface cells in the disc r <= R outside the barges' waterplanes, their sides on the
    hulls' walls: centres (p, 2) [m] and areas (p,) [m^2]."""
    x, dx = _cells([-HALF_LENGTH, HALF_LENGTH], cell)
    y, dy = _cells([s * yc + t * HALF_BEAM for yc in BARGE_Y for s in (-1, 1) for t in (-1, 1)], cell)
    X, Y = np.meshgrid(x, y, indexing="ij")
    A = np.outer(dx, dy).ravel()
    X, Y = X.ravel(), Y.ravel()
    inside = np.zeros(X.shape, dtype=bool)
    for yc in (-BARGE_Y[0], BARGE_Y[0]):
        inside |= (np.abs(X) < HALF_LENGTH) & (np.abs(Y - yc) < HALF_BEAM)
    keep = (np.hypot(X, Y) <= R) & ~inside
    return np.stack([X[keep], Y[keep]], axis=1), A[keep]


def first_order(solver, results, rao, xy):
    """Per frequency: total potential, gradient at z = 0 and phi_zz there, and the incident's."""
    from capytaine.bem.airy_waves import airy_waves_potential, airy_waves_velocity

    n = len(xy)
    pts = np.concatenate([np.column_stack([xy, np.full(n, -m * DZ)]) for m in range(3)])
    out = {}
    by_w: dict[float, list] = {}
    for r in results:
        by_w.setdefault(float(r.omega), []).append(r)
    for w, group in by_w.items():
        rad = [r for r in group if hasattr(r, "radiating_dof")]
        dif = [r for r in group if not hasattr(r, "radiating_dof")][0]
        order = list(rad[0].body.dofs)
        rad.sort(key=lambda r: order.index(r.radiating_dof))
        phi, grad = _fields_at_points(solver, rad + [dif], pts)
        x = rao[w]
        inc_p, inc_v = airy_waves_potential(pts, dif), airy_waves_velocity(pts, dif)
        tot_p = inc_p + phi[:, -1] + phi[:, :-1] @ x
        tot_v = inc_v + grad[:, :, -1] + grad[:, :, :-1] @ x
        fields = []
        for p, v in ((tot_p, tot_v), (inc_p, inc_v)):
            wz = v[:, 2].reshape(3, n)
            fields.append((p[:n], v[:n], (3 * wz[0] - 4 * wz[1] + wz[2]) / (2 * DZ)))
        out[w] = fields
    return out


def forcing(fi, fj, wi, wj, g):
    """Q_ij on z = 0 of the fields fi = (phi, grad, phi_zz) at omega_i and fj at omega_j."""
    mu = wi - wj
    (pi, vi, zi), (pj, vj, zj) = fi, fj
    a_i, a_j = -1j * wi * pi, -1j * wj * pj
    b_i = -wi ** 2 * vi[:, 2] + g * zi
    b_j = -wj ** 2 * vj[:, 2] + g * zj
    return (0.5j * mu * np.einsum("pk,pk->p", vi, vj.conj())
            + (a_i * b_j.conj() + a_j.conj() * b_i) / (4 * g))


def incident_part(mu, wi, wj, depth, g, rho, beta, centres, normals, areas, psi, nk):
    """-i mu rho int_SB (phi2I n_k - psi_k dphi2I/dn) dS of the deep first-order waves' phi2I."""
    K = (wi ** 2 - wj ** 2) / g
    C = 1j * mu * wi * wj / (g * K * np.tanh(K * depth) - mu ** 2)
    d = np.array([np.cos(beta), np.sin(beta)])
    z = centres[:, 2]
    phase = np.exp(1j * K * centres[:, :2] @ d)
    p2 = C * np.cosh(K * (z + depth)) / np.cosh(K * depth) * phase
    grad = np.stack([1j * K * d[0] * p2, 1j * K * d[1] * p2,
                     C * K * np.sinh(K * (z + depth)) / np.cosh(K * depth) * phase], axis=1)
    dn = np.einsum("pk,pk->p", grad, normals)
    return -1j * mu * rho * np.einsum("p,pm->m", areas, p2[:, None] * nk - psi * dn[:, None])


def _bem():
    """The first-order BEM of the pairs' frequencies, the model's RAOs and the quadratic QTF."""
    omegas = [OMEGA_J] + [round(OMEGA_J + m, 6) for m in MU]
    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 6.0, "symmetry": True},
                        hydrodynamics={"omega": omegas, "headings": [90.0], "mean_drift": True,
                                       "qtf": {"strip": max(MU)}, "infinite_frequency": False})
    env = case.environment
    setup, bodies = prepare_bem(case, "twin")
    solver = bem_solver()
    results = solve_problems(block_problems(setup, omegas), solver, keep_details=True)
    db = assemble_blocks(dataclasses.replace(setup, mean_drift=False), [block_of(setup, omegas, results)])
    op = qtf_operator(solver, results, omega=setup.omega, heading=setup.heading, strip=max(MU),
                      reference_points=np.array([b.reference_point for b in bodies]), rho=env.rho, g=env.g)
    rao = solve_rao(db, extra_damping=extra_damping(case, db))
    T = qtf_matrix(op, rao.motion)[0]                                  # (nw, nw, n)
    motion = {float(w): rao.motion[0, k] for k, w in enumerate(setup.omega)}
    return env, setup, solver, results, T, motion


def _psi(solver, setup, env, mu: float, xy: np.ndarray):
    """psi_k of unit velocity at mu on the free-surface points (p, modes), on the hull panels,
    and the generalised normals n_k of the hull panels."""
    import capytaine as cpt

    dofs = list(setup.body.dofs)
    body = setup.body
    pbs = [cpt.RadiationProblem(body=body, water_depth=env.water_depth, rho=env.rho, g=env.g,
                                radiating_dof=dofs[k], omega=mu) for k in MODES.values()]
    rr = [solver.solve(p, keep_details=True) for p in pbs]
    nh = int(body.mesh.nb_faces)
    psi_fs = _fields_at_points(solver, rr, np.column_stack([xy, np.zeros(len(xy))]))[0] / (-1j * mu)
    psi_b = np.stack([np.asarray(r.potential)[:nh] for r in rr], axis=1) / (-1j * mu)
    nk = np.stack([np.asarray(p.boundary_condition)[:nh] for p in pbs], axis=1) / (-1j * mu)
    return psi_fs, psi_b, nk


def free_surface(ctx, cell: float, radius: float) -> dict:
    """Per mu: the free-surface integrand's cell contributions (p, modes) [N/m^2, N m/m^2], the
    cells' distances from the origin, the incident part F_I (modes,) and the Q_II check."""
    env, setup, solver, results, _, motion = ctx
    global R
    saved, R = R, radius
    try:
        xy, area = grid(cell)
    finally:
        R = saved
    fo = first_order(solver, results, motion, xy)
    g, beta = env.g, float(setup.heading[0])
    plain = setup.body.mesh.merged() if hasattr(setup.body.mesh, "merged") else setup.body.mesh
    hull = (np.asarray(plain.faces_centers), np.asarray(plain.faces_normals), np.asarray(plain.faces_areas))
    out = {}
    for mu in MU:
        wi = round(OMEGA_J + mu, 6)
        (tot_i, inc_i), (tot_j, inc_j) = fo[wi], fo[OMEGA_J]
        Q_ii = forcing(inc_i, inc_j, wi, OMEGA_J, g)
        K = (wi ** 2 - OMEGA_J ** 2) / g
        analytic = 1j * mu * wi * OMEGA_J * np.exp(1j * K * xy @ np.array([np.cos(beta), np.sin(beta)]))
        projection = np.vdot(analytic, Q_ii) / np.vdot(analytic, analytic)     # 1 if the conventions agree
        check = max(float(np.abs(Q_ii - analytic).max() / np.abs(analytic).max()), float(abs(projection - 1)))
        QD = forcing(tot_i, tot_j, wi, OMEGA_J, g) - Q_ii
        psi_fs, psi_b, nk = _psi(solver, setup, env, mu, xy)
        F_I = incident_part(mu, wi, OMEGA_J, env.water_depth, g, env.rho, beta, *hull, psi_b, nk)
        contrib = (1j * mu * env.rho / g) * (area * QD)[:, None] * psi_fs
        out[mu] = (contrib, np.hypot(xy[:, 0], xy[:, 1]), F_I, check, len(xy))
    return out


def tail_bound(contrib: np.ndarray, r: np.ndarray, kappa: float) -> np.ndarray:
    """2 sqrt(2) a(R) / kappa per mode: a the largest |dF/dr| over rings of BIN m in the last
    TAIL_WINDOW m of the disc."""
    edges = np.arange(R - TAIL_WINDOW, R + 1e-9, BIN)
    k = np.digitize(r, edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    rings = np.zeros((len(edges) - 1, contrib.shape[1]), dtype=complex)
    np.add.at(rings, k[ok], contrib[ok])
    return 2 * np.sqrt(2) * np.abs(rings / BIN).max(axis=0) / kappa


def main() -> None:
    start = time.process_time()
    ctx = _bem()
    env, setup, _, _, T, _ = ctx
    base = free_surface(ctx, CELL, R)
    fine = free_surface(ctx, FINE, R_FINE)
    diag = np.abs(np.diagonal(T, axis1=0, axis2=1)).max(axis=1)       # (n,) max |T_ii|
    nodes = base[MU[0]][4]
    print(f"twin barges, 6 m panels, beam sea, 5 % roll damping; omega_j = {OMEGA_J} rad/s; free surface: "
          f"{nodes} cells of <= {CELL} m in r <= {R} m (check: {fine[MU[0]][4]} of <= {FINE} m in r <= "
          f"{R_FINE} m); phi_zz from z = 0, -{DZ}, -{2 * DZ} m")
    print(f"\n{'mu':>6} {'w_i':>6} {'mode':>6} {'|T_ij|':>9} {'|F_I|':>8} {'|F_FS|':>8} {'tail<=':>8} "
          f"{'FS r<=' + str(int(R_FINE)):>9} {'fine':>8} {'|F2|/|T_ij|':>11} {'bound/|T_ij|':>12} "
          f"{'bound/max|Tii|':>14}")
    figures: dict = {"omega_j": OMEGA_J, "cells": int(nodes), "pairs": {}}
    check = 0.0
    for mu in MU:
        wi = round(OMEGA_J + mu, 6)
        i, j = list(setup.omega).index(wi), list(setup.omega).index(OMEGA_J)
        contrib, r, F_I, chk, _ = base[mu]
        fcontrib, _, _, fchk, _ = fine[mu]
        check = max(check, chk, fchk)
        kappa = abs((wi ** 2 - OMEGA_J ** 2) / env.g) - float(dispersion(np.array([mu]), env.water_depth, g=env.g)[0])
        tail = tail_bound(contrib, r, kappa)
        for m, (name, k) in enumerate(MODES.items()):
            fs, inner, finer = contrib[:, m].sum(), contrib[r <= R_FINE, m].sum(), fcontrib[:, m].sum()
            tq = abs(T[i, j, k])
            F2 = F_I[m] + fs
            # the bound: |F2| plus the tail's bound plus the cells' discretisation change in r <= R_FINE
            bound = abs(F2) + tail[m] + abs(finer - inner)
            print(f"{mu:6.3f} {wi:6.3f} {name:>6} {tq / 1e3:9.2f} {abs(F_I[m]) / 1e3:8.2f} {abs(fs) / 1e3:8.2f} "
                  f"{tail[m] / 1e3:8.2f} {abs(inner) / 1e3:9.2f} {abs(finer) / 1e3:8.2f} {abs(F2) / tq:11.1%} "
                  f"{bound / tq:12.1%} {bound / diag[k]:14.1%}")
            figures["pairs"].setdefault(f"mu{int(round(mu * 1000)):03d}", {})[name] = {
                "omega_i": wi, "quadratic_kN": tq / 1e3, "incident_kN": abs(F_I[m]) / 1e3,
                "free_surface_kN": abs(fs) / 1e3, "tail_bound_kN": tail[m] / 1e3,
                "free_surface_inner_kN": abs(inner) / 1e3, "free_surface_inner_fine_kN": abs(finer) / 1e3,
                "second_order_over_quadratic": abs(F2) / tq, "bound_over_quadratic": bound / tq,
                "bound_over_max_diagonal": bound / diag[k], "kappa_per_m": kappa}
    figures["incident_forcing_check"] = check
    print(f"\nQ_II from the solved incident field against i mu w_i w_j e^(i K x.beta): largest deviation "
          f"{check:.1e} of its amplitude")
    print("kN/m^2 (sway, heave), kN m/m^2 (roll). |T_ij|: the quadratic part (pressure integration, "
          "unshifted); F_I: phi2I and its diffraction; F_FS: the free-surface integral over the disc; tail: "
          "its bound beyond R; fine: the inner disc on the finer cells; bound = |F_I + F_FS| + tail + "
          "|fine - coarse|; max|T_ii| over the pairs' 5 frequencies")
    print(f"CPU {time.process_time() - start:.0f} s")
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()

"""The free-surface forcing of validation/qtf_second_order.py (the second-order potential's bound).

The script's Q_ij is the difference-frequency part of -d/dt |grad phi|^2 + (1/g) phi_t
d/dz (phi_tt + g phi_z) in the QTF's convention. It is pointwise algebra in the fields at a
point, so it is checked against the instantaneous product of a bichromatic field built in the
time domain from arbitrary complex amplitudes, and against the deep-water incident wave's
closed form Q_II = i mu omega_i omega_j e^(i (k_i - k_j) x).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))

G = 9.81


def _script():
    import qtf_second_order

    return qtf_second_order


def test_forcing_is_the_difference_frequency_part_of_the_instantaneous_forcing():
    """Random amplitudes of phi, grad phi and phi_zz at omega_i = 0.625 and omega_j = 0.6 rad/s
    (common period 2 pi / 0.025 s): the time-domain forcing's component at mu, F(t) = Re sum sum
    Q_ij e^(-i mu t), equals Q_ij to 1e-10 of its size. A factor 1/2 or a conjugate misplaced
    fails by O(1)."""
    rng = np.random.default_rng(3)
    wi, wj = 0.625, 0.6
    mu = wi - wj

    def amplitudes():
        return (rng.normal(size=()) + 1j * rng.normal(size=()),
                rng.normal(size=3) + 1j * rng.normal(size=3),
                rng.normal(size=()) + 1j * rng.normal(size=()))

    fi, fj = amplitudes(), amplitudes()
    Q = _script().forcing(*[(np.atleast_1d(f[0]), f[1][None, :], np.atleast_1d(f[2])) for f in (fi, fj)],
                          wi, wj, G)[0]
    t = np.linspace(0.0, 2 * np.pi / mu, 4096, endpoint=False)

    def real(amplitude, w):
        return (np.multiply.outer(amplitude, np.exp(-1j * w * t))).real

    grad = sum(real(f[1], w) for f, w in ((fi, wi), (fj, wj)))                  # (3, t)
    phi_t = sum(real(-1j * w * f[0], w) for f, w in ((fi, wi), (fj, wj)))
    b = sum(real(-w ** 2 * f[1][2] + G * f[2], w) for f, w in ((fi, wi), (fj, wj)))
    square = np.einsum("kt,kt->t", grad, grad)
    rest = phi_t * b / G

    def component(x):                     # x(t) = c e^(-i mu t) + conj + other frequencies
        return np.mean(x * np.exp(1j * mu * t))

    expected = 1j * mu * component(square) + component(rest)       # -d/dt of c e^(-i mu t)
    assert abs(Q - expected) <= 1e-10 * abs(expected)


def test_incident_forcing_is_the_deep_water_closed_form():
    """Deep-water waves of unit amplitude, phi = -i g / omega e^(kz + ikx): Q_II = i mu omega_i
    omega_j e^(i (k_i - k_j) x) at z = 0, to 1e-12 (the term b vanishes by the dispersion
    relation)."""
    wi, wj = 0.7, 0.6
    x = np.linspace(-200.0, 200.0, 41)

    def field(w):
        k = w ** 2 / G
        phi = -1j * G / w * np.exp(1j * k * x)
        grad = np.stack([1j * k * phi, np.zeros_like(phi), k * phi], axis=1)
        return phi, grad, k ** 2 * phi

    Q = _script().forcing(field(wi), field(wj), wi, wj, G)
    closed = 1j * (wi - wj) * wi * wj * np.exp(1j * (wi ** 2 - wj ** 2) / G * x)
    assert np.abs(Q - closed).max() <= 1e-12 * np.abs(closed).max()


def test_cells_cover_the_disc_outside_the_waterplanes():
    """The free-surface cells' areas sum to the disc's minus the two waterplanes, to the disc
    edge's staircase (half a cell along the circumference), and no cell lies in a waterplane."""
    s = _script()
    xy, area = s.grid(s.CELL)
    exact = np.pi * s.R ** 2 - 2 * (2 * s.HALF_LENGTH) * (2 * s.HALF_BEAM)
    assert abs(area.sum() - exact) <= 2 * np.pi * s.R * s.CELL / 2
    for yc in (-s.BARGE_Y[0], s.BARGE_Y[0]):
        assert not np.any((np.abs(xy[:, 0]) < s.HALF_LENGTH) & (np.abs(xy[:, 1] - yc) < s.HALF_BEAM))


def test_incident_part_by_haskind_equals_the_direct_diffraction_of_phi2_incident():
    """The script's incident part, -i mu rho int (phi2I n_k - psi_k dphi2I/dn) dS with psi_k of
    unit velocity at mu, against the direct solve: phi2D with d phi2D/dn = -d phi2I/dn on a
    floating box (20 x 10 x 4 m, 2 m panels, 50 m water, mu = 0.1 rad/s between 0.7 and 0.6
    rad/s, beam and quartering sea), F = -i mu rho int (phi2I + phi2D) n_k dS, sway, heave,
    roll and surge. Haskind's reciprocity holds for the discrete BEM to its discretisation:
    measured 2e-4 (sway, surge) and 2e-5 (heave) of each mode's force, roll 1.7 % on these 2 m
    panels and 0.96 % on 1 m panels (first order): 0.1 % allowed, roll 3 %. A sign or a factor
    i mu wrong fails by O(1)."""
    import capytaine as cpt
    from capytaine.bem.problems_and_results import LinearPotentialFlowProblem

    s = _script()
    rtol = np.array([1e-3, 1e-3, 3e-2, 1e-3])      # sway, heave, roll, surge
    rho, depth, wi, wj = 1025.0, 50.0, 0.7, 0.6
    mu = wi - wj
    mesh = cpt.mesh_parallelepiped(size=(20.0, 10.0, 8.0), center=(0.0, 0.0, 0.0),
                                   resolution=(10, 5, 4)).immersed_part()
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)))
    solver = cpt.BEMSolver()
    modes = ["Sway", "Heave", "Roll", "Surge"]
    pbs = [cpt.RadiationProblem(body=body, water_depth=depth, rho=rho, g=G, radiating_dof=d, omega=mu)
           for d in modes]
    rr = [solver.solve(p) for p in pbs]
    centres, normals, areas = (np.asarray(mesh.faces_centers), np.asarray(mesh.faces_normals),
                               np.asarray(mesh.faces_areas))
    psi = np.stack([np.asarray(r.potential) for r in rr], axis=1) / (-1j * mu)
    nk = np.stack([np.asarray(p.boundary_condition) for p in pbs], axis=1) / (-1j * mu)
    K = (wi ** 2 - wj ** 2) / G
    C = 1j * mu * wi * wj / (G * K * np.tanh(K * depth) - mu ** 2)
    for beta in (np.pi / 2, np.pi / 4):
        haskind = s.incident_part(mu, wi, wj, depth, G, rho, beta, centres, normals, areas, psi, nk)
        d = np.array([np.cos(beta), np.sin(beta)])
        z = centres[:, 2]
        phase = np.exp(1j * K * centres[:, :2] @ d)
        p2 = C * np.cosh(K * (z + depth)) / np.cosh(K * depth) * phase
        grad = np.stack([1j * K * d[0] * p2, 1j * K * d[1] * p2,
                         C * K * np.sinh(K * (z + depth)) / np.cosh(K * depth) * phase], axis=1)
        pb = LinearPotentialFlowProblem(body=body, water_depth=depth, rho=rho, g=G, omega=mu,
                                            boundary_condition=-np.einsum("pk,pk->p", grad, normals))
        p2d = np.asarray(solver.solve(pb).potential)
        direct = -1j * mu * rho * np.einsum("p,pm->m", areas, (p2 + p2d)[:, None] * nk)
        err = np.abs(haskind - direct)
        assert np.all(err <= rtol * np.abs(direct) + 1e-9 * np.abs(direct).max()), (haskind, direct)

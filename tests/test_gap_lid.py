"""The gap's damping lid (simcat.hydro.gaplid) on two small boxes with a narrow gap.

Two 4 m x 2 m x 1 m boxes, 0.6 m clear gap, 0.5 m panels (160 hull + 16 lid panels), deep
water; the gap's piston mode lies near omega = 2.9 rad/s. Reference for the lid: route (a) of
the issue, built here on Capytaine's own solver: each lid panel a massless flap with its own
heave DOF, condensed per frequency with the restoring rho g area / (1 + i eps). It shares no
code with simcat's route (b) (the lid rows of the influence matrices).
"""

from __future__ import annotations

import numpy as np
import pytest

cpt = pytest.importorskip("capytaine")

from simcat.hydro.gaplid import (  # noqa: E402
    direct_model,
    find_gaps,
    make_gap_lid,
    solve_frequency,
    taper_weight,
    waterline_boxes,
)
from simcat.hydro.meshing import box_mesh  # noqa: E402

RHO, G = 1025.0, 9.81
L, BEAM, T, GAP, PS = 4.0, 2.0, 1.0, 0.6, 0.5
YC = (BEAM + GAP) / 2
BETA = np.array([np.pi / 2])


def _dofs(centers, refs):
    dofs = {}
    for i, ref in enumerate(refs):
        mask = ((centers[:, 1] < 0) if i == 0 else (centers[:, 1] > 0))[:, None] * 1.0
        for k, n in enumerate(("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")):
            ax = np.eye(3)[k % 3]
            f = np.broadcast_to(ax, centers.shape) if k < 3 else np.cross(ax, centers - np.array(ref))
            dofs[f"b{i}__{n}"] = f * mask
    return dofs


@pytest.fixture(scope="module")
def pair():
    m1 = box_mesh(length=L, beam=BEAM, draft=T, panel_size=PS).translated([0, -YC, 0])
    m2 = box_mesh(length=L, beam=BEAM, draft=T, panel_size=PS).translated([0, YC, 0])
    hull = m1.join(m2)
    rects = find_gaps(waterline_boxes([m1, m2]))
    lid = make_gap_lid(rects, panel_size=PS)
    cm = hull.to_capytaine(name="hull")
    body = cpt.FloatingBody(mesh=cm, dofs=_dofs(np.asarray(cm.faces_centers), [[0, -YC, 0], [0, YC, 0]]))
    return dict(hull=hull, lid=lid, body=body, model=direct_model(body, hull, lid, ()), rects=rects)


def test_gap_found_between_facing_sides(pair):
    # the clear gap over the common length, and no gap across a third hull in between
    assert pair["rects"] == [pytest.approx((-2.0, 2.0, -0.3, 0.3))]
    boxes = [(-2, 2, -3, -1), (-2, 2, 1, 3), (-1, 1, -0.5, 0.5)]
    gaps = find_gaps(boxes)
    assert (-2, 2, -1, 1) not in gaps
    assert sorted(gaps) == sorted([(-1, 1, -1, -0.5), (-1, 1, 0.5, 1)])
    assert len(pair["lid"].mesh.faces) == 16
    assert pair["lid"].area == pytest.approx(4.0 * 0.6)


def test_taper_falls_to_zero_at_the_gap_ends():
    rect = (-10.0, 10.0, -1.0, 1.0)
    x = np.array([[-9.99, 0, 0], [-8.0, 0, 0], [0.0, 0, 0], [9.99, 0, 0]])
    w = taper_weight(x, rect, 0.1)      # 2 m of taper at each end
    assert w[0] < 1e-3 and w[3] < 1e-3
    assert w[1] == pytest.approx(1.0) and w[2] == pytest.approx(1.0)
    assert np.all(taper_weight(x, rect, 0.0) == 1.0)


def _capytaine(body, omega, method):
    solver = cpt.BEMSolver(method=method)
    names = list(body.dofs)
    F = np.zeros((12, 12), complex)
    for j, d in enumerate(names):
        r = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=d, omega=omega, rho=RHO))
        F[:, j] = [r.forces[q] for q in names]
    dr = solver.solve(cpt.DiffractionProblem(body=body, wave_direction=BETA[0], omega=omega, rho=RHO))
    return F, np.array([dr.forces[q] for q in names])


@pytest.mark.parametrize("method", ["indirect", "direct"])
def test_eps_zero_is_capytaine_without_lid(pair, method):
    """eps = 0: the lid panels carry no source (indirect) / no lid term (direct), so the hull
    rows are Capytaine's own system: equal to round-off."""
    w = 2.0
    F, fd = _capytaine(pair["body"], w, method)
    sol = solve_frequency(pair["model"], omega=w, headings=BETA, epsilons=[0.0], weight=None,
                          depth=np.inf, rho=RHO, g=G, method=method)
    assert np.abs(sol.radiation_force[0] - F).max() <= 1e-9 * np.abs(F).max()
    assert np.abs(sol.diffraction_force[0, 0] - fd).max() <= 1e-9 * np.abs(fd).max()


def _route_a(pair, omega, epsilons):
    """Lid panels as massless flaps (heave DOFs), condensed with rho g a / (1 + i eps)."""
    hull, lid = pair["hull"], pair["lid"]
    joint = hull.join(lid.mesh)
    cm = joint.to_capytaine(name="joint")
    nh, nl = len(hull.faces), len(lid.mesh.faces)
    dofs = {k: np.vstack([v, np.zeros((nl, 3))]) for k, v in pair["body"].dofs.items()}
    for p in range(nl):
        f = np.zeros((nh + nl, 3))
        f[nh + p, 2] = 1.0
        dofs[f"lid{p}"] = f
    body = cpt.FloatingBody(mesh=cm, dofs=dofs)
    names = list(dofs)
    solver = cpt.BEMSolver()
    F = np.zeros((len(names), len(names)), complex)
    for j, d in enumerate(names):
        r = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=d, omega=omega, rho=RHO))
        F[:, j] = [r.forces[q] for q in names]
    dr = solver.solve(cpt.DiffractionProblem(body=body, wave_direction=BETA[0], omega=omega, rho=RHO))
    from capytaine.bem.airy_waves import froude_krylov_force

    fk = froude_krylov_force(dr)
    fexc = np.array([dr.forces[q] + fk[q] for q in names])
    fk_hull = np.array([fk[q] for q in names[:12]])
    H, Lx = slice(0, 12), slice(12, None)
    areas = np.asarray(cm.faces_areas)[nh:]
    out = []
    for eps in epsilons:
        inv = np.linalg.inv(np.diag(RHO * G * areas / (1 + 1j * eps)) - F[Lx, Lx])
        out.append(dict(F=F[H, H] + F[H, Lx] @ inv @ F[Lx, H],
                        diffraction=fexc[H] + F[H, Lx] @ inv @ fexc[Lx] - fk_hull,
                        zeta_rad=(inv @ F[Lx, H]).T, zeta_dif=inv @ fexc[Lx]))
    return out


def test_routes_a_and_b_agree(pair):
    """Route (b) (simcat) against route (a) (flaps on Capytaine's solver), eps 0.02 and 0.05,
    near the piston mode: forces within 0.3 %, elevations on the lid within 0.5 % of their
    largest value (measured 0.05 % and 0.15 %: the two discretise the lid differently,
    piecewise-constant flap velocity against piecewise-constant source), and the change the
    lid makes agrees within 2 %."""
    w, eps = 2.8, [0.0, 0.02, 0.05]
    ref = _route_a(pair, w, eps)
    sol = solve_frequency(pair["model"], omega=w, headings=BETA, epsilons=eps, weight=pair["lid"].weight,
                          depth=np.inf, rho=RHO, g=G, probes=pair["lid"].mesh.centers)
    for e, r in enumerate(ref):
        F = sol.radiation_force[e]
        assert np.abs(F - r["F"]).max() <= 3e-3 * np.abs(r["F"]).max()
        assert np.abs(sol.diffraction_force[e, 0] - r["diffraction"]).max() <= 3e-3 * np.abs(r["diffraction"]).max()
        assert np.abs(sol.radiation_elevation[e] - r["zeta_rad"]).max() <= 5e-3 * np.abs(r["zeta_rad"]).max()
        assert np.abs(sol.diffraction_elevation[e, 0] - r["zeta_dif"]).max() <= 5e-3 * np.abs(r["zeta_dif"]).max()
    change_b = sol.radiation_force[2].imag - sol.radiation_force[0].imag
    change_a = ref[2]["F"].imag - ref[0]["F"].imag
    assert np.abs(change_b - change_a).max() <= 0.02 * np.abs(change_a).max()
    assert np.abs(change_a).max() > 0.05 * np.abs(ref[0]["F"].imag).max()   # the lid matters here


OMEGA_SWEEP = np.array([2.6, 2.8, 2.9, 3.0, 3.2])
EPS_SWEEP = [0.0, 0.01, 0.02, 0.05]


@pytest.fixture(scope="module")
def sweep(pair):
    centre = np.array([[0.0, 0.0, 0.0]])
    return [solve_frequency(pair["model"], omega=w, headings=BETA, epsilons=EPS_SWEEP,
                            weight=pair["lid"].weight, depth=np.inf, rho=RHO, g=G, probes=centre)
            for w in OMEGA_SWEEP]


def test_lid_dissipates_energy(pair, sweep):
    """eps > 0 dissipates: B stays symmetric (to the BEM's own level at eps = 0) and positive
    semi-definite, and the power the lid absorbs, B_lid = rho nu eps / omega Re int_L phi_i
    conj(phi_j) dS per unit motion amplitude, is part of B: B - B_lid (what radiates to the far
    field) stays positive semi-definite. A lid of the wrong sign feeds energy in: the gap peak
    would rise (test_gap_peak_falls)."""
    areas = pair["model"].lid_areas
    for w, sol in zip(OMEGA_SWEEP, sweep, strict=True):
        nu = w**2 / G
        B = sol.radiation_force.imag / w
        asym0 = np.abs(B[0] - B[0].T).max() / np.abs(B[0]).max()
        for e, eps in enumerate(EPS_SWEEP):
            scale = np.abs(B[e]).max()
            assert np.abs(B[e] - B[e].T).max() / scale <= 1.5 * asym0 + 1e-3
            Bs = 0.5 * (B[e] + B[e].T)
            assert np.linalg.eigvalsh(Bs).min() >= -1e-3 * scale
            phi = sol.lid_potential_radiation[e]                       # (n_dof, n_lid)
            B_lid = RHO * nu * eps / w * np.real((phi * areas) @ phi.conj().T)
            assert np.linalg.eigvalsh(B_lid).min() >= -1e-9 * scale
            assert np.linalg.eigvalsh(Bs - B_lid).min() >= -2e-3 * scale
            if eps > 0:
                assert np.trace(B_lid) > 1e-3 * np.trace(Bs)            # the lid does absorb


def test_gap_peak_falls_monotonically(sweep):
    """The piston mode's sway damping peak and the gap's elevation peak (beam sea, centre of
    the gap) fall strictly as eps grows 0, 0.01, 0.02, 0.05 (measured 122 -> 88 kN s/m and
    4.43 -> 2.98 m/m over 19 frequencies); A and B stay symmetric (above)."""
    b22 = np.array([[s.radiation_force[e, 1, 1].imag / w for e in range(len(EPS_SWEEP))]
                    for w, s in zip(OMEGA_SWEEP, sweep, strict=True)])
    eta = np.array([[abs(s.diffraction_elevation[e, 0, 0]) for e in range(len(EPS_SWEEP))] for s in sweep])
    peak_b, peak_eta = b22.max(axis=0), eta.max(axis=0)
    assert np.all(np.diff(peak_b) < 0) and np.all(np.diff(peak_eta) < 0)
    assert peak_b[-1] < 0.8 * peak_b[0] and peak_eta[-1] < 0.75 * peak_eta[0]
    # the gap's elevation at resonance is several times the incident wave without the lid
    assert peak_eta[0] > 3.0


def test_added_mass_symmetric_with_lid(sweep):
    for w, sol in zip(OMEGA_SWEEP, sweep, strict=True):
        A = sol.radiation_force.real / w**2
        asym0 = np.abs(A[0] - A[0].T).max() / np.abs(A[0]).max()
        for e in range(len(EPS_SWEEP)):
            assert np.abs(A[e] - A[e].T).max() / np.abs(A[e]).max() <= 1.5 * asym0 + 1e-3


def test_mode_damping_recovers_a_known_resonance():
    """A single-mode transfer function with a background: the fit returns its omega_n and zeta
    (exact data: to 1e-6), on a grid only a few points across the peak."""
    from simcat.freqdomain.gap import epsilon_for_damping, mode_damping

    w = np.arange(0.50, 0.75, 0.01)
    for wn, z in ((0.62, 0.01), (0.6, 0.05)):
        h = (0.3 - 0.1j) / (wn**2 - w**2 - 2j * z * wn * w) + (0.8 + 0.2j) - 0.4 * w
        got = mode_damping(w, h, near=0.6)
        assert got.omega_n == pytest.approx(wn, rel=1e-6) and got.zeta == pytest.approx(z, rel=1e-5)
    assert epsilon_for_damping([0.0, 0.02, 0.05], [0.03, 0.04, 0.055], 0.05) == pytest.approx(0.04)
    with pytest.raises(ValueError, match="below"):
        epsilon_for_damping([0.0, 0.02, 0.05], [0.03, 0.04, 0.055], 0.01)


@pytest.mark.parametrize("method", ["indirect", "direct"])
def test_symmetric_blocks_equal_the_dense_solve(pair, method):
    """The nested xOz + yOz reflections: the lid-modified system solved block by block in the
    characters' basis equals the dense solve, lid tapered, probes on and off the lid (to the
    Green function's own difference between the quarter and the whole mesh, ~3e-5)."""
    from simcat.hydro.gaplid import _Symmetric

    lid = make_gap_lid(pair["rects"], panel_size=PS, taper=0.25)
    dense = direct_model(pair["body"], pair["hull"], lid, ())
    sym = direct_model(pair["body"], pair["hull"], lid, ("xOz", "yOz"))
    probes = np.array([[0.3, 0.1, 0.0], [3.0, 0.0, 0.0], [-1.0, 2.5, 0.0]])
    kw = dict(omega=2.9, headings=np.array([np.pi / 2, np.pi]), epsilons=[0.0, 0.05], depth=np.inf,
              rho=RHO, g=G, probes=probes, method=method)
    a = solve_frequency(dense, weight=lid.weight, **kw)
    b = solve_frequency(sym, weight=lid.weight, **kw)      # weights in the lid's own panel order
    for key in ("radiation_force", "diffraction_force", "radiation_elevation", "diffraction_elevation"):
        x, y = getattr(a, key), getattr(b, key)
        assert np.abs(x - y).max() <= 2e-4 * np.abs(x).max(), key
    S, K = cpt.BEMSolver().engine.build_matrices(sym.cpt_mesh, sym.cpt_mesh, free_surface=0.0,
                                                 water_depth=np.inf, wavenumber=1.0)
    assert _Symmetric.of(S, K, sym.lid_index, np.ones(len(sym.lid_index))).N == 4


def test_elevation_between_collocation_points_is_capytaines(pair):
    """eps = 0: the elevation anywhere on z = 0 (here at random points of the gap, between the
    lid's collocation points, and off the lid) comes from the solved sources, phi = S sigma,
    which is Capytaine's compute_free_surface_elevation on the same sources: equal to round-off
    (1e-9 of the largest; a linear interpolation between the lid's centres was 1-8 % off)."""
    rng = np.random.default_rng(7)
    inside = np.c_[rng.uniform(-L / 2, L / 2, 10), rng.uniform(-GAP / 2, GAP / 2, 10), np.zeros(10)]
    pts = np.vstack([inside, [[L / 2, 0.3, 0.0], [0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.5, 2.6, 0.0]]])
    w, body = 2.9, pair["body"]
    sol = solve_frequency(pair["model"], omega=w, headings=BETA, epsilons=[0.0], weight=None,
                          depth=np.inf, rho=RHO, g=G, probes=pts)
    solver = cpt.BEMSolver()
    names = list(body.dofs)
    for j in (1, 2, 3):
        r = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=names[j], omega=w, rho=RHO))
        ref = solver.compute_free_surface_elevation(pts[:, :2], r)
        assert np.abs(sol.radiation_elevation[0, j] - ref).max() <= 1e-9 * np.abs(ref).max()
    dif = solver.solve(cpt.DiffractionProblem(body=body, wave_direction=BETA[0], omega=w, rho=RHO))
    ref = solver.compute_free_surface_elevation(pts[:, :2], dif) + np.exp(1j * w**2 / G * pts[:, 1])
    assert np.abs(sol.diffraction_elevation[0, 0] - ref).max() <= 1e-9 * np.abs(ref).max()


def test_lid_elevation_from_sources_with_eps(pair):
    """eps = 0.05: at the lid's collocation points the elevation is the kinematic condition's
    (i omega / g)(1 + i eps) phi_L of the solved lid potential (to round-off), and between
    them it is continuous across the panels' edges (the single layer is): points 1e-7 m either
    side of an edge differ by less than 1e-5 of the largest elevation."""
    lid = pair["lid"]
    w, eps = 2.9, 0.05
    x_edge = np.unique(lid.mesh.vertices[:, 0])[1:-1]
    y0 = lid.mesh.centers[0, 1]
    side = np.concatenate([np.c_[x_edge - 1e-7, np.full_like(x_edge, y0), 0 * x_edge],
                           np.c_[x_edge + 1e-7, np.full_like(x_edge, y0), 0 * x_edge]])
    pts = np.vstack([lid.mesh.centers, side])
    n_lid, n_e = len(lid.mesh.centers), len(x_edge)
    sol = solve_frequency(pair["model"], omega=w, headings=BETA, epsilons=[eps], weight=lid.weight,
                          depth=np.inf, rho=RHO, g=G, probes=pts)
    kinematic = (1j * w / G) * (1 + 1j * eps) * sol.lid_potential_radiation[0]
    eta = sol.radiation_elevation[0]
    assert np.abs(eta[:, :n_lid] - kinematic).max() <= 1e-12 * np.abs(kinematic).max()
    jump = eta[:, n_lid:n_lid + n_e] - eta[:, n_lid + n_e:]
    assert np.abs(jump).max() <= 1e-5 * np.abs(eta).max()
    assert np.abs(eta).max() > 0.1      # the heave of a box raises the gap's water


def test_symmetric_hulls_give_mirrored_elevations(pair):
    """Hulls symmetric fore-aft and port-starboard: the lid mesh (0.3 m panels, 4 x 14)
    maps to itself under both mirrors, and the elevation at mirrored probes (the default
    probes on the gap's centreline, random points of the gap between the lid's centres, and
    points off it) is mirrored, tapered lid and eps = 0.05 included: beam sea under x -> -x,
    head sea under y -> -y, a box's heave under x -> -x. To round-off (1e-12) with the planes
    of symmetry, to the Green function's own asymmetry (measured 2e-6) on the dense mesh (the
    linear interpolation between lid centres differed by 1.2e-3 here, 0.19 % at the end
    probes of the shipped twin barges)."""
    lid = make_gap_lid(pair["rects"], panel_size=0.3, taper=0.25)
    c = lid.mesh.centers
    for m in ([-1, 1, 1], [1, -1, 1]):
        mirrored = np.sort(np.round(c * m, 9).view("f8,f8,f8"), axis=0)
        assert np.array_equal(mirrored, np.sort(np.round(c, 9).view("f8,f8,f8"), axis=0))
    rng = np.random.default_rng(3)
    p = np.c_[rng.uniform(-L / 2, L / 2, 6), rng.uniform(-GAP / 2, GAP / 2, 6), np.zeros(6)]
    s = (np.arange(11) + 0.5) / 11
    centreline = np.c_[L * (s - 0.5), 0 * s, 0 * s]
    p = np.vstack([centreline, p, [[1.0, 0.15, 0.0], [0.73, GAP / 2, 0.0], [3.1, 0.4, 0.0], [1.2, 2.6, 0.0]]])
    n = len(p)
    pts = np.vstack([p, p * [-1, 1, 1], p * [1, -1, 1]])
    for planes, tol in (((), 1e-5), (("xOz", "yOz"), 1e-12)):
        model = direct_model(pair["body"], pair["hull"], lid, planes)
        sol = solve_frequency(model, omega=2.9, headings=np.array([np.pi / 2, 0.0]), epsilons=[0.0, 0.05],
                              weight=lid.weight, depth=np.inf, rho=RHO, g=G, probes=pts)
        e = sol.diffraction_elevation
        beam, head, heave = e[:, 0], e[:, 1], sol.radiation_elevation[:, 2]
        assert np.abs(beam[:, :n] - beam[:, n:2 * n]).max() <= tol * np.abs(beam).max(), planes
        assert np.abs(head[:, :n] - head[:, 2 * n:]).max() <= tol * np.abs(head).max(), planes
        assert np.abs(heave[:, :n] - heave[:, n:2 * n]).max() <= tol * np.abs(heave).max(), planes

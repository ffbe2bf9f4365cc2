"""Validation case of a decoupled generalised mode (docs/validation.md): a floating hemisphere
cut into two quarter-spheres joined by a hinge through the sphere's centre.

Every point of a sphere's surface turned about an axis through its centre moves along the
surface, so the hinge mode (each quarter turning by -+1/2 about the hinge line y through the
centre, :mod:`simcat.hydro.modes`) has zero normal velocity everywhere: in the exact problem it
radiates nothing and feels no wave (A_i7 = B_i7 = A_inf_i7 = F_7 = 0 for every DOF i, at every
frequency), so simcat's BEM of the mode (a Capytaine custom dof) must give zero to the flat
panels' error. Its restoring has a closed form too: the pressure on the sphere passes through
the centre, so the buoyancy moment of a quarter turned about the centre is zero and only gravity
restores, C77 = 2 (1/2)^2 (-m_h g z_G) with m_h, z_G each quarter's mass and centre of gravity
(the waterplane and volume terms cancel exactly: rho g pi R^4 / 8 = rho g (pi R^3 / 3)(3 R / 8)).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .closed_forms import RHO, G, _case, _env, hemisphere_mesh
from .core import Check, Outcome, register, relative_check, save_figure

R_SPHERE = 5.0


def _write_gdf(mesh, path: Path) -> None:
    rows = ["simcat validate: quarter sphere", f"1.0 {G}", "0 0", str(len(mesh.faces))]
    rows += [f"{x:.10f} {y:.10f} {z:.10f}" for x, y, z in mesh.corners.reshape(-1, 3)]
    path.write_text("\n".join(rows) + "\n")


def quarter_sphere_hinge(n_polar: int, n_azimuth: int, out: Path, *, hinge_x: float = 0.0,
                         omega: tuple[float, ...] = (0.6, 1.0, 1.4)) -> dict:
    """Solve the hemisphere R = 5 m cut at x = 0 into two hulls, one group with a hinge about
    the y axis through (hinge_x, 0, 0): the normalised coefficients of the hinge mode.

    Parameters
    ----------
    n_polar, n_azimuth : int
        The hemisphere mesh's rings and sectors (``n_azimuth`` a multiple of 4: the cut is on
        panel edges).
    out : Path
        Folder for the two GDF files (removed after the solve).
    hinge_x : float
        The hinge line's x [m]; 0 is the sphere's centre (the closed form), another value a
        mode that does radiate (the test's control).
    omega : tuple of float
        Frequencies [rad/s].

    Returns
    -------
    dict
        ``added_mass``: max |A_77| / (m_d (R/2)^2); ``coupling``: max over i < 7 of |A_i7|,
        |B_i7| / omega, |A_inf_i7| / (m_d R/2); ``excitation``: max |F_7| / (rho g pi R^2 R/2),
        with m_d = rho 2/3 pi R^3 (R/2: the largest displacement of the mode per unit angle);
        ``C77`` and ``C77_closed`` [N m/rad], ``M77`` and ``M77_closed`` [kg m^2], ``panels``,
        ``omega`` and the curves ``A77``, ``B77`` (normalised as above, by omega).
    """
    from ...hydro.bem import solve_case
    from ...hydro.bodies import configuration_bodies
    from ...hydro.meshing import PanelMesh
    from ...hydro.modes import mode_matrices

    if n_azimuth % 4:
        raise ValueError(f"quarter_sphere_hinge: n_azimuth must be a multiple of 4, not {n_azimuth}")
    R, zg, k = R_SPHERE, -3 * R_SPHERE / 8, 2.0
    mesh = hemisphere_mesh(R, n_polar, n_azimuth)
    bodies, files = [], []
    for name, sign in (("fore", 1.0), ("aft", -1.0)):
        path = out / f"quarter_sphere_{name}_{len(mesh.faces)}.gdf"
        _write_gdf(PanelMesh(mesh.vertices, mesh.faces[sign * mesh.centers[:, 0] > 0]), path)
        files.append(path)
        bodies.append({"name": name, "hull": {"type": "mesh", "file": str(path), "format": "gdf"},
                       "center_of_gravity": [sign * 3 * R / 8, 0.0, zg], "radii_of_gyration": [k, k, k],
                       "mass": "displacement"})
    raw = {"name": "validate_quarter_spheres", "environment": _env(), "bodies": bodies,
           "groups": [{"name": "sphere", "members": ["fore", "aft"], "reference_point": [0.0, 0.0, 0.0],
                       "modes": [{"name": "hinge", "kind": "hinge", "point": [hinge_x, 0.0, 0.0],
                                  "axis": [0.0, 1.0, 0.0], "body": "aft", "body_b": "fore"}]}],
           "mesh": {"panel_size": 2 * np.pi * R / n_azimuth, "symmetry": True},
           "hydrodynamics": {"omega": list(omega), "headings": [0.0, 45.0]}}
    case = _case(raw, out)
    try:
        db = solve_case(case)
        (body,) = configuration_bodies(case)
        mass, stiffness = mode_matrices(body, rho=RHO, g=G)
    finally:
        for path in files:
            path.unlink(missing_ok=True)
    w = np.asarray(db.omega)
    m_d, arm = RHO * 2 / 3 * np.pi * R**3, R / 2
    a, b = db.added_mass[:, :, 6], db.radiation_damping[:, :, 6] / w[:, None]
    a_inf = np.zeros(7) if db.added_mass_inf is None else db.added_mass_inf[:, 6]
    coupling = max(np.abs(a[:, :6]).max(), np.abs(b[:, :6]).max(), np.abs(a_inf[:6]).max()) / (m_d * arm)
    m_h = body.hull_parts[0][0]           # each quarter's mass: its mesh's displacement [kg]
    return {"added_mass": float(max(np.abs(a[:, 6]).max(), abs(a_inf[6])) / (m_d * arm**2)),
            "coupling": float(coupling),
            "excitation": float(np.abs(db.excitation_force[..., 6]).max() / (RHO * G * np.pi * R**2 * arm)),
            "C77": float(stiffness[6, 6]), "C77_closed": float(2 * 0.25 * (-m_h * G * zg)),
            "M77": float(mass[6, 6]),
            # each quarter: (1/2)^2 (I_yy about its G + m |G|^2), G = (-+3R/8, 0, -3R/8)
            "M77_closed": float(2 * 0.25 * m_h * (k**2 + 2 * (3 * R / 8) ** 2)),
            "panels": len(mesh.faces), "omega": w,
            "A77": a[:, 6] / (m_d * arm**2), "B77": b[:, 6] / (m_d * arm**2)}


def zero_tolerance(n_azimuth: int) -> float:
    """The tolerance of the mode's zero coefficients on a mesh of ``n_azimuth`` sectors:
    0.04 t^2, t = 2 pi / n_azimuth the sector angle.

    The flat panels' normals are not radial, which leaves an O(h^2) normal velocity; measured
    (the largest of the three normalised quantities, the heave-hinge coupling): 1.08e-3 on
    6 x 24 panels, 6.1e-4 on 8 x 32, 1.5e-4 on 16 x 64, i.e. 0.016 t^2 on each; the tolerance
    is 2.5 times that constant.
    """
    return float(0.04 * (2 * np.pi / n_azimuth) ** 2)


@register("generalised_mode_sphere", "a decoupled generalised mode: a hemisphere cut in two "
          "quarters hinged through its centre radiates nothing; C77 and M77 in closed form")
def generalised_mode_sphere(quick: bool, out: Path) -> Outcome:
    n_polar, n_az = (8, 32) if quick else (16, 64)
    r = quarter_sphere_hinge(n_polar, n_az, out)
    zero = "exact: a sphere turned about its centre moves along its surface (zero normal velocity)"
    tol = zero_tolerance(n_az)
    checks = [Check("mode_added_mass", r["added_mass"], 0.0, zero, r["added_mass"], tol,
                    "abs/scale", "(m_d (R/2)^2)"),
              Check("mode_couplings", r["coupling"], 0.0, zero, r["coupling"], tol, "abs/scale",
                    "(m_d R/2)"),
              Check("mode_excitation", r["excitation"], 0.0, zero, r["excitation"], tol, "abs/scale",
                    "(rho g pi R^2 R/2)")]
    # the polygonal sphere's waterplane and volume: the cylinder case's 2.5 x the inscribed
    # polygon's area deficit 1 - sin(t)/t (t = 2 pi / n_azimuth); measured 0.96 % on 32 sectors
    t = 2 * np.pi / n_az
    checks.append(relative_check("C77", r["C77"], r["C77_closed"], tolerance=float(2.5 * (1 - np.sin(t) / t)),
                                 source="closed form: buoyancy moment zero about the centre, "
                                        "C77 = (1/2) m_h g (-z_G)", unit="N m/rad"))
    checks.append(relative_check("M77", r["M77"], r["M77_closed"], tolerance=1e-12, unit="kg m^2",
                                 source="closed form: 2 (1/2)^2 m_h (k^2 + |G|^2), m_h the mesh's displacement"))
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    ax.semilogy(r["omega"], np.abs(r["A77"]), "b-o", label="|A77| / (m_d (R/2)^2)")
    ax.semilogy(r["omega"], np.abs(r["B77"]), "r-s", label="|B77| / (omega m_d (R/2)^2)")
    ax.axhline(1e-3, color="k", ls="--", lw=0.8, label="tolerance")
    ax.set_xlabel("omega [rad/s]")
    ax.set_ylabel("hinge mode's coefficient (exact: 0)")
    ax.set_title(f"quarter spheres hinged through the centre, {r['panels']} panels")
    ax.legend(fontsize=8)
    notes = ("The mode is simcat's own hinge mode (`[[groups.modes]]`, solved as a custom dof by "
             "simcat's BEM); the exact answer is zero for every hydrodynamic coefficient of the "
             "mode, so the errors are absolute, scaled by the displaced mass and the mode's largest "
             "displacement R/2. It also checks `hinge_mode_barge`'s complement: that case is an "
             "equivalence of two simcat models, this one a closed form.")
    return Outcome(checks, save_figure(fig, out, "generalised_mode_sphere"), notes)

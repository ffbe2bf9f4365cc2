"""Mean drift of freely floating bodies by pressure integration and by control surface, three meshes.

Prints, for a floating hemisphere (R = 4 m) and a truncated cylinder (R = 4 m, T = 3 m, panels
graded towards the bilge), each freely floating in deep water (mass = displaced mass, the
centre of gravity at the centre of the displaced volume, homogeneous inertia; head waves,
omega = 0.6 to 2.0 rad/s, through the heave resonance), on three meshes refined by 2:

- the RAO's drift by hull pressure integration on all six DOFs (``rao/mean_drift_pressure``;
  forces along the global axes, moments about the centre of gravity, which is also the point
  the body turns about: the reference point; no mean second-order offset of that point),
- the control surface's surge, heave and pitch (``rao/mean_drift_control_surface``: the flux
  through it and, for heave and pitch, the free surface inside it; sway, roll and yaw vanish by
  symmetry),
- the far field of the same motion (surge),
- the observed order p = ln(|f1 - f2| / |f2 - f3|) / ln 2 and the Richardson value
  f3 + (f3 - f2) / (2^p - 1) where 0.5 <= p <= 4 (else "-": not in the asymptotic range),
- the difference d = PI - CS of the two methods on each mesh (they share the first-order
  solution, so d is the pressure integration's own error once the control surface has
  converged), its rate towards zero log2(d1 / d2), log2(d2 / d3) (1 for a first-order error
  that vanishes; a missing term would leave d at a constant and the rate at 0), and d
  extrapolated at first order, 2 d3 - d2,
- for the cylinder at its pitch resonance (1.5 rad/s), d split by pairs of the first-order
  unknowns (the wave, surge, heave, pitch: the form's entries x_a^* Q_ac x_c + c.c.), on
  the three meshes: each pair's d falls on its own, none stays;
- the reference itself: the control surface of the cylinder at 1.5 rad/s on 512 panels with
  its box 3 m (the default: the larger of the draft and twice the panel size), 6 m and 9 m
  clear of the hull (a momentum balance does not depend on the surface).

Run: ``PYTHONPATH=. python validation/drift_convergence.py`` (about 4 minutes on one core; the
last item alone with the argument ``margins``); the output is kept in
validation/out/drift_convergence.txt and quoted in docs/drift.md.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from drift_sharp_edges import ring_cylinder  # noqa: E402
from figures_out import write_figures  # noqa: E402

from simcat.hydro.drift import drift_operator, far_field_drift, mean_drift  # noqa: E402

RHO, G = 1025.0, 9.81
OMEGA = np.array([0.6, 1.0, 1.5, 2.0])
NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def free_floating(mesh):
    """(operator, RAO (1, nw, 6)) of a freely floating homogeneous body on ``mesh``."""
    solver, results, motion, cog = solved_free_floating(mesh, OMEGA)
    op = drift_operator(solver, results, omega=OMEGA, heading=np.array([0.0]), reference_points=cog[None],
                        rho=RHO, g=G, control_surface=True)
    return op, motion


def solved_free_floating(mesh, omega: np.ndarray):
    """(solver, solved problems, RAO (1, nw, 6), centre of gravity) of a freely floating
    homogeneous body on ``mesh`` in head waves at ``omega``."""
    import capytaine as cpt

    rigid = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)))
    cog = np.asarray(rigid.center_of_buoyancy)
    rigid = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=cog), center_of_mass=cog)
    mass = np.asarray(rigid.compute_rigid_body_inertia(rho=RHO).values)
    stiffness = np.asarray(rigid.compute_hydrostatic_stiffness(rho=RHO, g=G).values)
    centres = np.asarray(mesh.faces_centers)
    dofs = {f"b__{NAMES[k]}": (np.broadcast_to(np.eye(3)[k], centres.shape).copy() if k < 3
                               else np.cross(np.eye(3)[k - 3], centres - cog)) for k in range(6)}
    body = cpt.FloatingBody(mesh=mesh, dofs=dofs, name="b")
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=w) for w in omega for d in dofs]
    problems += [cpt.DiffractionProblem(body=body, wave_direction=0.0, omega=w) for w in omega]
    solver = cpt.BEMSolver()
    results = solver.solve_all(problems, keep_details=True)
    ds = cpt.assemble_dataset(results, hydrostatics=False)
    names = list(dofs)
    motion = np.zeros((1, len(omega), 6), dtype=complex)
    for k, w in enumerate(omega):
        a = ds["added_mass"].sel(omega=w).sel(radiating_dof=names, influenced_dof=names).values
        b = ds["radiation_damping"].sel(omega=w).sel(radiating_dof=names, influenced_dof=names).values
        f = (ds["diffraction_force"] + ds["Froude_Krylov_force"]).sel(omega=w, wave_direction=0.0)
        f = f.sel(influenced_dof=names).values
        # rows: influenced DOF; Capytaine's added_mass is (radiating, influenced)
        h = -w ** 2 * (mass + a.T) - 1j * w * b.T + stiffness
        motion[0, k] = np.linalg.solve(h, f)
    return solver, results, motion, cog


def _order(f: np.ndarray) -> tuple[float, float]:
    d1, d2 = f[1] - f[0], f[2] - f[1]
    if d2 == 0 or d1 == 0 or np.sign(d1) != np.sign(d2):
        return np.nan, np.nan
    p = np.log(abs(d1 / d2)) / np.log(2.0)
    if not 0.5 <= p <= 4.0:
        return p, np.nan
    return p, f[2] + d2 / (2 ** p - 1)


def table(label: str, meshes: list) -> list:
    rows = []
    for mesh in meshes:
        op, motion = free_floating(mesh)
        pressure = mean_drift(op, motion)[0]
        surface = mean_drift(op, motion, method="control_surface")[0]
        far = far_field_drift(op, motion, omega=OMEGA, heading=np.array([0.0]), water_depth=np.inf,
                              rho=RHO, g=G)[0]
        rows.append((mesh.nb_faces, pressure, surface, far, np.abs(motion[0]), op, motion[0]))
    panels = " / ".join(str(r[0]) for r in rows)
    print(f"\n{label}: {panels} panels; per unit amplitude squared, kN/m^2 and kN m/m^2")
    scale = np.abs(rows[-1][3][:, 0]).max() / 1e3          # the largest far-field surge
    print("  omega | mode  | |RAO| (3 meshes)  | pressure integration (3 meshes)   p  Richardson | "
          "control surface (3 meshes)         p  Richardson | far field | PI - CS")
    for k, w in enumerate(OMEGA):
        kw = w ** 2 / G
        for mode, name in ((0, "surge"), (2, "heave"), (4, "pitch")):
            pi = np.array([r[1][k, mode] for r in rows]) / 1e3
            p_pi, x_pi = _order(pi)
            rao = [r[4][k, mode] / (kw if mode >= 3 else 1.0) for r in rows]
            head = f"  {w:4.2f}" if mode == 0 else " " * 6
            line = (f"{head}  | {name:5} | {rao[0]:5.2f} {rao[1]:5.2f} {rao[2]:5.2f} | {pi[0]:8.3f} {pi[1]:8.3f} "
                    f"{pi[2]:8.3f} {p_pi:5.2f} {x_pi:9.3f}  | ")
            cs = np.array([r[2][k, mode] for r in rows]) / 1e3
            p_cs, x_cs = _order(cs)
            line += f"{cs[0]:8.3f} {cs[1]:8.3f} {cs[2]:8.3f} {p_cs:5.2f} {x_cs:9.3f}  | "
            if mode == 0:
                line += (f"{rows[-1][3][k, 0] / 1e3:8.3f}  | {100 * (pi[2] - cs[2]) / scale:+6.1f}%")
            else:
                line += f"{'':8}  | {100 * (pi[2] - cs[2]) / max(abs(cs[2]), 1e-9):+6.1f}%"
            print(line)
    print("  (|RAO|: heave m/m, pitch rad/m over k; PI - CS on the finest mesh: surge over the largest "
          "far-field surge of the table, heave and pitch over CS; p, Richardson: nan where the three values "
          "are not monotonic)")
    differences(rows, scale)
    return rows


def differences(rows: list, scale: float) -> None:
    """d = PI - CS on each mesh, its rate towards zero and its first-order extrapolation."""
    print("  PI - CS [kN/m^2, kN m/m^2] on the three meshes, log2 of successive ratios (1: a first-order error "
          "that vanishes), d extrapolated 2 d3 - d2 (relative as PI - CS above)")
    for k, w in enumerate(OMEGA):
        for mode, name in ((0, "surge"), (2, "heave"), (4, "pitch")):
            d = np.array([r[1][k, mode] - r[2][k, mode] for r in rows]) / 1e3
            cs = rows[-1][2][k, mode] / 1e3
            ref = scale if mode == 0 else max(abs(cs), 1e-9)
            if np.abs(d).max() < 1e-3 * max(scale, abs(cs), 1e-9):
                continue
            rate = [np.log2(abs(d[i] / d[i + 1])) if d[i + 1] != 0 and np.sign(d[i]) == np.sign(d[i + 1])
                    else np.nan for i in (0, 1)]
            extrap = 2 * d[2] - d[1]
            print(f"  {w:4.2f} {name:5} | {d[0]:9.3f} {d[1]:9.3f} {d[2]:9.3f} | rate {rate[0]:5.2f} {rate[1]:5.2f}"
                  f" | 2 d3 - d2 {extrap:8.3f} ({100 * extrap / ref:+5.1f}%; d3 {100 * d[2] / ref:+5.1f}%)")


PAIRS = {"wave": 0, "surge": 1, "heave": 3, "pitch": 5}


def pairs(rows: list, k: int) -> None:
    """d = PI - CS at OMEGA[k] split by pairs of the unknowns x = [1, X] (head seas: surge, heave, pitch)."""
    print(f"  PI - CS at {OMEGA[k]} rad/s by pairs of x = [wave, X]: x_a^* Q_ac x_c + c.c. [kN/m^2, kN m/m^2], "
          "PI and CS finest, d on the three meshes")
    names = list(PAIRS)
    for mode, row in ((0, "surge"), (2, "heave"), (4, "pitch")):
        for ia, a in enumerate(names):
            for c in names[ia:]:
                vals = []
                for r in rows:
                    op, motion = r[5], r[6]
                    x = np.concatenate([[1.0], motion[k]])
                    one = []
                    for q in (op.quadratic[0, k, mode], op.control_surface[0, k, mode]):
                        v = np.conj(x[PAIRS[a]]) * q[PAIRS[a], PAIRS[c]] * x[PAIRS[c]]
                        if a != c:
                            v += np.conj(x[PAIRS[c]]) * q[PAIRS[c], PAIRS[a]] * x[PAIRS[a]]
                        one.append(v.real / 1e3)
                    vals.append(one)
                if max(abs(v[0]) + abs(v[1]) for v in vals) < 1.0:
                    continue
                d = [v[0] - v[1] for v in vals]
                print(f"  {row:5} {a:>5}-{c:<5} | PI {vals[-1][0]:9.2f} CS {vals[-1][1]:9.2f} | d {d[0]:8.2f} "
                      f"{d[1]:8.2f} {d[2]:8.2f}")


def margins() -> dict:
    """The cylinder's control-surface drift at 1.5 rad/s (512 panels) with three box margins."""
    import simcat.hydro.drift_control as drift_module

    global OMEGA
    keep, OMEGA = OMEGA, np.array([1.5])
    plain = drift_module.control_surfaces
    found = {}
    print("\n4. the reference: control surface of the cylinder at 1.5 rad/s, 512 panels, box margin "
          "[m] -> surge, heave, pitch [kN/m^2, kN m/m^2]")
    try:
        for margin in (3.0, 6.0, 9.0):
            drift_module.control_surfaces = functools.partial(plain, margin=margin)
            op, motion = free_floating(ring_cylinder(4.0, 3.0, 32, 8, graded=True))
            cs = mean_drift(op, motion, method="control_surface")[0, 0, [0, 2, 4]] / 1e3
            print(f"  margin {margin:3.0f} m: {cs[0]:8.3f} {cs[1]:9.3f} {cs[2]:10.3f}")
            found[f"m{margin:.0f}"] = dict(zip(("surge", "heave", "pitch"), map(float, cs), strict=True))
    finally:
        drift_module.control_surfaces = plain
        OMEGA = keep
    return found


def unit_hemisphere() -> dict:
    """The heave drift of a free hemisphere R = 1 m at omega = 1 rad/s over rho g R, 3 meshes."""
    import capytaine as cpt

    global OMEGA
    keep, OMEGA = OMEGA, np.array([1.0])
    values = []
    for n in (12, 24, 48):
        mesh = cpt.mesh_sphere(radius=1.0, center=(0, 0, 0), resolution=(n, n)).immersed_part()
        op, motion = free_floating(mesh)
        values.append(mean_drift(op, motion)[0, 0, 2] / (RHO * G * 1.0))
    OMEGA = keep
    p, rich = _order(np.array(values))
    print(f"\n3. hemisphere R = 1 m, omega = 1 rad/s: heave drift / (rho g R) = "
          f"{values[0]:.4f} / {values[1]:.4f} / {values[2]:.4f} on 72 / 288 / 1152 panels, "
          f"p = {p:.2f}, Richardson {rich:.4f}")
    return {"mesh1": values[0], "mesh2": values[1], "mesh3": values[2], "p": p, "richardson": rich}


def main() -> None:
    import capytaine as cpt

    print("Freely floating bodies in head waves, deep water; moments about the centre of gravity.")
    hemisphere = table("1. hemisphere R = 4 m",
          [cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(n, n)).immersed_part() for n in (12, 24, 48)])
    rows = table("2. truncated cylinder R = 4 m, T = 3 m, graded to the bilge",
                 [ring_cylinder(4.0, 3.0, 16 * m, 4 * m, graded=True) for m in (1, 2, 4)])
    pairs(rows, int(np.argmin(np.abs(OMEGA - 1.5))))
    unit = unit_hemisphere()
    box = margins()
    print(f"wrote {write_figures(__file__, figures(hemisphere, rows, unit, box))}")


def figures(hemisphere: list, cylinder: list, unit: dict, box: dict) -> dict:
    """The printed figures for validation/out/drift_convergence.json (validation/figures_out.py):
    ``<hull>.w<omega>.<mode>.{pi, cs, d}.mesh<1-3>`` (kN/m^2, kN m/m^2), ``far`` (surge, finest), the
    observed orders and Richardson values, ``d_rate1/2``, ``d_extrap`` and the relative
    ``pi_cs_error`` (finest) and ``extrap_error`` (fractions, and ``_percent``);
    ``unit_hemisphere`` (over rho g R) and ``margins.m<3|6|9>`` (kN/m^2, kN m/m^2)."""
    out: dict = {"unit_hemisphere": unit, "margins": box}
    for hull, rows in (("hemisphere", hemisphere), ("cylinder", cylinder)):
        scale = np.abs(rows[-1][3][:, 0]).max() / 1e3
        out[hull] = {"panels": {f"mesh{i + 1}": r[0] for i, r in enumerate(rows)}}
        for k, w in enumerate(OMEGA):
            for mode, name in ((0, "surge"), (2, "heave"), (4, "pitch")):
                pi, cs = (np.array([r[j][k, mode] for r in rows]) / 1e3 for j in (1, 2))
                d = pi - cs
                ref = scale if mode == 0 else max(abs(cs[2]), 1e-9)
                rec = {"pi": {f"mesh{i + 1}": float(v) for i, v in enumerate(pi)},
                       "cs": {f"mesh{i + 1}": float(v) for i, v in enumerate(cs)},
                       "d": {f"mesh{i + 1}": float(v) for i, v in enumerate(d)},
                       "pi_cs_error": float(d[2] / ref),
                       "d_extrap": float(2 * d[2] - d[1]), "extrap_error": float((2 * d[2] - d[1]) / ref)}
                if mode == 0:       # the far field: surge, sway, yaw
                    rec["far"] = float(rows[-1][3][k, 0]) / 1e3
                rec["pi_cs_error_percent"] = 100 * rec["pi_cs_error"]
                rec["extrap_error_percent"] = 100 * rec["extrap_error"]
                rec["p_pi"], rec["richardson_pi"] = map(float, _order(pi))
                rec["p_cs"], rec["richardson_cs"] = map(float, _order(cs))
                for i in (0, 1):
                    same = d[i + 1] != 0 and np.sign(d[i]) == np.sign(d[i + 1])
                    rec[f"d_rate{i + 1}"] = float(np.log2(abs(d[i] / d[i + 1]))) if same else float("nan")
                out[hull].setdefault(f"w{w:.1f}".replace(".", "_"), {})[name] = rec
    return out


if __name__ == "__main__":
    if sys.argv[1:] == ["margins"]:
        margins()
    else:
        main()

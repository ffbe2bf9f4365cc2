"""Pressure-integration drift with prescribed motions: smooth hull against sharp bilge.

Prints, for prescribed unit motions (heave, roll, pitch, all six at fixed random phases;
rotations about a point off the axis, waves at 30 deg, deep water, omega = 1 rad/s), the
surge drift by hull pressure integration (``rao/mean_drift``'s method) beside Capytaine's far
field of the same motion, on

1. a floating hemisphere, R = 4 m (no sharp edge): three meshes, the error falls as O(h);
2. a truncated cylinder, R = 4 m, T = 3 m (a 270 deg bilge): uniform meshes (the error falls
   as h^(1/3) to h^(1/2)), and panels graded towards the bilge on the same panel count.

Run: ``PYTHONPATH=. python validation/drift_sharp_edges.py`` (about a minute). The numbers are
quoted in docs/drift.md; the errors also go to validation/out/drift_sharp_edges.json
(``figures.<hull>.<mesh>.<motion>.error``, a fraction, and ``error_percent``; validation/figures_out.py).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from figures_out import write_figures  # noqa: E402

from simcat.hydro.drift import drift_operator, far_field_drift, mean_drift
from simcat.hydro.meshing import cylinder_mesh

RHO, G = 1025.0, 9.81
OMEGA, HEADING = 1.0, np.deg2rad(30.0)
REF = np.array([0.5, 0.3, -1.0])
NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def _motions() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(1)
    scale = np.array([1.0, 1.0, 1.0, 0.25, 0.25, 0.25])
    out = {"fixed": np.zeros(6, dtype=complex)}
    for k in (2, 3, 4):
        out[NAMES[k].lower()] = scale * np.eye(6)[k] * np.exp(1j * rng.uniform(0, 2 * np.pi))
    out["all six"] = (rng.normal(size=6) + 1j * rng.normal(size=6)) * scale
    return out


def _operator(mesh):
    import capytaine as cpt

    centres = np.asarray(mesh.faces_centers)
    dofs = {f"b__{NAMES[k]}": (np.broadcast_to(np.eye(3)[k], centres.shape).copy() if k < 3
                               else np.cross(np.eye(3)[k - 3], centres - REF)) for k in range(6)}
    body = cpt.FloatingBody(mesh=mesh, dofs=dofs, name="b")
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=OMEGA) for d in dofs]
    problems.append(cpt.DiffractionProblem(body=body, wave_direction=HEADING, omega=OMEGA))
    solver = cpt.BEMSolver()
    return drift_operator(solver, solver.solve_all(problems, keep_details=True), omega=np.array([OMEGA]),
                          heading=np.array([HEADING]), reference_points=REF[None], rho=RHO, g=G,
                          control_surface=False)


def ring_cylinder(radius: float, draft: float, n_theta: int, n_z: int, *, graded: bool):
    """Capytaine mesh of a truncated cylinder: n_z rows on the side and n_z rings on the
    bottom, uniform or (``graded``) fine at the bilge by a cosine law."""
    import capytaine as cpt

    s = np.linspace(0.0, 1.0, n_z + 1)
    z = -draft * np.cos(np.pi * s / 2) if graded else -draft * (1 - s)    # -draft .. 0
    r = radius * np.sin(np.pi * s / 2) if graded else radius * s          # 0 .. radius
    theta = np.linspace(0.0, 2 * np.pi, n_theta + 1)[:-1]
    ring = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1)
    side = np.concatenate([ring * radius + [0.0, 0.0, zz] for zz in z])
    bottom = np.concatenate([[[0.0, 0.0, -draft]]] + [ring * rr + [0.0, 0.0, -draft] for rr in r[1:]])
    verts = np.concatenate([side, bottom])
    off = len(side)
    faces = []
    for k in range(n_z):                                    # side
        for j in range(n_theta):
            j2 = (j + 1) % n_theta
            faces.append([k * n_theta + j, k * n_theta + j2, (k + 1) * n_theta + j2, (k + 1) * n_theta + j])
    for j in range(n_theta):                                # bottom
        j2 = (j + 1) % n_theta
        faces.append([off, off + 1 + j2, off + 1 + j, off + 1 + j])
        for k in range(n_z - 1):
            a, b = off + 1 + k * n_theta, off + 1 + (k + 1) * n_theta
            faces.append([a + j, b + j, b + j2, a + j2])
    mesh = cpt.Mesh(verts, np.array(faces), name="cylinder")
    normals, centres = np.asarray(mesh.faces_normals), np.asarray(mesh.faces_centers)
    # normals out of the hull: -z on the bottom, radial on the side
    out = np.where((np.abs(centres[:, 2] + draft) < 1e-9)[:, None], [0.0, 0.0, -1.0], centres * [1.0, 1.0, 0.0])
    flip = np.sum(normals * out, axis=1) < 0
    faces = [f[::-1] if fl else f for f, fl in zip(faces, flip, strict=True)]
    return cpt.Mesh(verts, np.array(faces), name="cylinder")


def _key(label: str) -> str:
    """A JSON key of a mesh or motion label: 'h = 2.1 m' -> 'h2_1', 'graded 24 x 6' -> 'graded_24x6'."""
    return re.sub(r"_+", "_", label.replace(" x ", "x").replace("=", "").replace(".", "_")
                  .replace(" m", "").replace(" ", "_")).strip("_")


def _rows(label: str, meshes: list) -> dict:
    motions = _motions()
    figures: dict = {}
    print(f"\n{label}: surge drift F_x [kN/m^2], pressure integration (far field), error")
    print(f"   {'mesh':>16} {'panels':>6} | " + " | ".join(f"{m:>22}" for m in motions))
    for name, mesh in meshes:
        op = _operator(mesh)
        cells = []
        row = figures[_key(name)] = {"panels": int(mesh.nb_faces)}
        for motion, X in motions.items():
            x = X[None, None, :]
            near = mean_drift(op, x)[0, 0, 0]
            far = far_field_drift(op, x, omega=np.array([OMEGA]), heading=np.array([HEADING]),
                                  water_depth=np.inf, rho=RHO, g=G)[0, 0, 0]
            cells.append(f"{near / 1e3:6.2f} ({far / 1e3:6.2f}) {100 * (near / far - 1):+5.1f}%")
            row[_key(motion)] = {"near": float(near), "far": float(far), "error": float(near / far - 1),
                                 "error_percent": float(100 * (near / far - 1))}
        print(f"   {name:>16} {mesh.nb_faces:6d} | " + " | ".join(cells))
    return figures


def main() -> None:
    import capytaine as cpt

    hemisphere = _rows("1. floating hemisphere R = 4 m",
          [(f"h = {2 * np.pi * 4 / n:.1f} m", cpt.mesh_sphere(radius=4.0, center=(0, 0, 0),
                                                               resolution=(n, n)).immersed_part())
           for n in (12, 25, 50)])
    cylinder = _rows("2. truncated cylinder R = 4 m, T = 3 m",
          [(f"uniform {ps} m", cylinder_mesh(radius=4.0, draft=3.0, panel_size=ps).to_capytaine(name="c"))
           for ps in (2.0, 1.0, 0.5)]
          + [("uniform 24 x 6", ring_cylinder(4.0, 3.0, 24, 6, graded=False)),
             ("graded 24 x 6", ring_cylinder(4.0, 3.0, 24, 6, graded=True)),
             ("graded 48 x 12", ring_cylinder(4.0, 3.0, 48, 12, graded=True))])
    print(f"wrote {write_figures(__file__, {'hemisphere': hemisphere, 'cylinder': cylinder})}")


if __name__ == "__main__":
    main()

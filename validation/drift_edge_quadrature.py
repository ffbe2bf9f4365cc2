"""Pressure integration with and without the edge-aware quadrature, three meshes, three hulls.

Prints, for freely floating bodies in deep head waves (homogeneous, G at the centre of
buoyancy, moments about G; :func:`drift_convergence.solved_free_floating`), on three meshes
refined by 2:

1. the truncated cylinder R = 4 m, T = 3 m at its pitch resonance, 1.5 rad/s (panels graded to
   the bilge by the cosine law, 128 / 512 / 2048 panels);
2. the floating hemisphere R = 4 m at 1.5 rad/s (no sharp edge: the rule finds no edge panel
   and changes nothing; 72 / 288 / 1152 panels);
3. a barge, a box 20 x 10 x 3 m from simcat's own meshing (uniform 2 / 1 / 0.5 m panels), at
   0.8 and 1.2 rad/s;
4. the same barge on the same panel counts graded by the cosine law (``box_mesh(grading=
   "cosine")``: fine at the bilges, the corners and the waterline),
5. the velocity the rule fits, above the keel of the fixed barge on two meshes,

the surge, heave and pitch drift by pressure integration with the midpoint rule (``rao/
mean_drift_pressure``) and with the edge-aware rule (:mod:`simcat.hydro.drift_edges`,
``drift_operator(edge_quadrature=True)``), the control surface (the reference: equal to the far
field in surge), the far field's surge, the observed order p = log2(|f1 - f2| / |f2 - f3|) of
each method, the difference d = PI - CS relative to the reference (surge: over the hull's largest
far-field surge of the table, else over |CS|) on each mesh and its first-order extrapolation
2 d3 - d2; and each hull held fixed (surge: the waterline and squared-velocity terms only)
against its far field.

Run: ``PYTHONPATH=. python validation/drift_edge_quadrature.py`` (about 8 minutes on one core;
item 5 alone with the argument ``profile``); the output is kept in validation/out/drift_edge_quadrature.txt and .json
(``figures.<hull>.<omega>.<mode>.mesh<i>.{pi_mid,pi_edge,cs}`` in kN/m^2 and kN m/m^2,
``.mesh<i>.{d_mid,d_edge}`` the relative differences as fractions; ``.order_mid``, ``.order_edge``,
``.extrapolated_mid``, ``.extrapolated_edge`` (fractions), ``.far`` for surge), quoted in
docs/drift.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from drift_convergence import RHO, G, solved_free_floating  # noqa: E402
from drift_sharp_edges import ring_cylinder  # noqa: E402
from figures_out import write_figures  # noqa: E402

from simcat.hydro.drift import drift_operator, far_field_drift, mean_drift  # noqa: E402
from simcat.hydro.drift_edges import edge_rule  # noqa: E402

MODES = ((0, "surge"), (2, "heave"), (4, "pitch"))


def _drifts(mesh, omega: np.ndarray) -> dict:
    solver, results, motion, cog = solved_free_floating(mesh, omega)
    common = dict(omega=omega, heading=np.array([0.0]), reference_points=cog[None], rho=RHO, g=G)
    plain = drift_operator(solver, results, **common)
    edge = drift_operator(solver, results, **common, control_surface=False, edge_quadrature=True)
    rule = edge_rule(np.asarray(mesh.vertices), np.asarray(mesh.faces), np.asarray(mesh.faces_centers),
                     np.asarray(mesh.faces_normals), np.asarray(mesh.faces_areas))
    fixed = np.zeros_like(motion)
    return {"panels": int(mesh.nb_faces), "edge_panels": len(rule),
            "fixed": {"pi_mid": mean_drift(plain, fixed)[0, :, 0] / 1e3,
                      "pi_edge": mean_drift(edge, fixed)[0, :, 0] / 1e3,
                      "far": far_field_drift(plain, fixed, omega=omega, heading=np.array([0.0]), water_depth=np.inf,
                                             rho=RHO, g=G)[0, :, 0] / 1e3},
            "pi_mid": mean_drift(plain, motion)[0], "pi_edge": mean_drift(edge, motion)[0],
            "cs": mean_drift(plain, motion, method="control_surface")[0],
            "far": far_field_drift(plain, motion, omega=omega, heading=np.array([0.0]), water_depth=np.inf,
                                   rho=RHO, g=G)[0]}


def _order(f: list[float]) -> float:
    d1, d2 = f[1] - f[0], f[2] - f[1]
    if d1 == 0 or d2 == 0 or np.sign(d1) != np.sign(d2):
        return float("nan")
    return float(np.log2(abs(d1 / d2)))


def hull(label: str, key: str, meshes: list, omega: np.ndarray) -> dict:
    rows = [_drifts(m, omega) for m in meshes]
    print(f"\n{label}: {' / '.join(str(r['panels']) for r in rows)} panels "
          f"({' / '.join(str(r['edge_panels']) for r in rows)} on the edge rows); kN/m^2, kN m/m^2")
    scale = max(float(np.abs(rows[-1]["far"][:, 0]).max()), 1e-9)
    out: dict = {"panels": [r["panels"] for r in rows], "edge_panels": [r["edge_panels"] for r in rows]}
    for k, w in enumerate(omega):
        slot = out[f"w{w:g}".replace(".", "_")] = {}
        print(f"  omega {w:g} rad/s | PI midpoint (3 meshes)  p | PI edge rule (3 meshes)  p | CS (3 meshes)"
              f" | far | d = PI - CS midpoint / edge rule [%], 2 d3 - d2")
        for mode, name in MODES:
            f = {q: [float(r[q][k, mode]) / 1e3 for r in rows] for q in ("pi_mid", "pi_edge", "cs")}
            ref = scale / 1e3 if mode == 0 else max(abs(f["cs"][-1]), 1e-9)
            d = {q: [100 * (a - c) / ref for a, c in zip(f[q], f["cs"], strict=True)] for q in ("pi_mid", "pi_edge")}
            ext = {q: 2 * d[q][2] - d[q][1] for q in d}
            slot[name] = {f"mesh{i + 1}": {"pi_mid": f["pi_mid"][i], "pi_edge": f["pi_edge"][i], "cs": f["cs"][i],
                                           "d_mid": d["pi_mid"][i] / 100, "d_edge": d["pi_edge"][i] / 100}
                          for i in range(3)}
            slot[name].update(order_mid=_order(f["pi_mid"]), order_edge=_order(f["pi_edge"]),
                              extrapolated_mid=ext["pi_mid"] / 100, extrapolated_edge=ext["pi_edge"] / 100)
            if mode == 0:
                slot[name]["far"] = float(rows[-1]["far"][k, 0]) / 1e3
            far = f"{rows[-1]['far'][k, 0] / 1e3:8.3f}" if mode == 0 else " " * 8

            def three(v: list[float]) -> str:
                return " ".join(f"{x:9.2f}" for x in v)

            print(f"  {name:5} | {three(f['pi_mid'])} {_order(f['pi_mid']):5.2f} | {three(f['pi_edge'])} "
                  f"{_order(f['pi_edge']):5.2f} | {three(f['cs'])} | {far} | "
                  + " ".join(f"{x:+6.1f}" for x in d["pi_mid"]) + f" ({ext['pi_mid']:+5.1f}) / "
                  + " ".join(f"{x:+6.1f}" for x in d["pi_edge"]) + f" ({ext['pi_edge']:+5.1f})")
    print("  the same hull fixed, surge [kN/m^2]: PI midpoint / PI edge rule / far field on the three meshes")
    for k, w in enumerate(omega):
        fx = {q: [float(r["fixed"][q][k]) for r in rows] for q in ("pi_mid", "pi_edge", "far")}
        out[f"w{w:g}".replace(".", "_")]["fixed_surge"] = {
            f"mesh{i + 1}": {q: fx[q][i] for q in fx} | {"error_mid": fx["pi_mid"][i] / fx["far"][i] - 1,
                                                         "error_edge": fx["pi_edge"][i] / fx["far"][i] - 1}
            for i in range(3)}
        print(f"  omega {w:g}: " + " | ".join(f"{fx['pi_mid'][i]:7.3f} / {fx['pi_edge'][i]:7.3f} / {fx['far'][i]:7.3f}"
                                              for i in range(3)))
    return out


def profile() -> None:
    """The velocity the rule fits: |v_z| at the panel centres of the aft face (x = -10 m, the
    row at y = h / 2) of the fixed barge above the keel, 1 m and 0.5 m panels, diffraction at
    1.2 rad/s, with the excess over the row at 1.75 m and its local slope."""
    import capytaine as cpt
    from capytaine.bem.airy_waves import airy_waves_velocity

    from simcat.hydro.drift import _fields
    from simcat.hydro.meshing import box_mesh

    print("\n5. |v_z| [m/s per m] on the aft face above the keel, fixed barge, diffraction at 1.2 rad/s: "
          "distance from the keel [m]: |v_z|")
    for ps in (1.0, 0.5):
        mesh = box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=ps).to_capytaine(name="barge")
        body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)), name="b")
        solver = cpt.BEMSolver()
        res = [solver.solve(cpt.DiffractionProblem(body=body, wave_direction=0.0, omega=1.2), keep_details=True)]
        _, vel, _ = _fields(solver, res, mesh, np.zeros((0, 3)), mesh.nb_faces)
        c = np.asarray(mesh.faces_centers)
        v = vel[:, :, 0] + airy_waves_velocity(c, res[0])
        on = np.flatnonzero(np.isclose(c[:, 0], -10.0) & np.isclose(c[:, 1], ps / 2))
        on = on[np.argsort(c[on, 2])]
        print(f"  {ps} m panels: " + "  ".join(f"{c[i, 2] + 3.0:.2f}: {abs(v[i, 2]):.3f}" for i in on))


def main() -> None:
    import capytaine as cpt

    from simcat.hydro.meshing import box_mesh

    figures = {
        "cylinder": hull("1. truncated cylinder R = 4 m, T = 3 m, graded to the bilge", "cylinder",
                         [ring_cylinder(4.0, 3.0, 16 * m, 4 * m, graded=True) for m in (1, 2, 4)], np.array([1.5])),
        "hemisphere": hull("2. hemisphere R = 4 m", "hemisphere",
                           [cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(n, n)).immersed_part()
                            for n in (12, 24, 48)], np.array([1.5])),
        "barge": hull("3. barge 20 x 10 x 3 m, uniform panels 2 / 1 / 0.5 m", "barge",
                      [box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=ps).to_capytaine(name="barge")
                       for ps in (2.0, 1.0, 0.5)], np.array([0.8, 1.2])),
        "barge_graded": hull("4. the same barge, the same panel counts graded by the cosine law "
                             "(box_mesh(grading='cosine'))", "barge_graded",
                             [box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=ps,
                                       grading="cosine").to_capytaine(name="barge") for ps in (2.0, 1.0, 0.5)],
                             np.array([0.8, 1.2])),
    }
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    if sys.argv[1:] == ["profile"]:
        profile()
    else:
        main()
        profile()

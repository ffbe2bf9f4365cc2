"""Penalty hinge and rigid link against exact constraint elimination, and the seed's Ch. 4 beams.

Run: ``python validation/connectors_penalty.py``. Pure numpy (no BEM): each body's mass and
hydrostatic matrices from the case (simcat.hydro.bodies), a radiation-like damping of 10% of
the mass per second, no added mass. Prints

1. Newman's hinged barges (cases/newman_hinged_barges.toml, hinge about y at x = 0, z = 0):
   the largest relative error of the body motions X_b over omega in [0.2, 2] rad/s, penalty hinge
   vs the exact reduced model X_b = G q, for several penalty ratios, and the penalty mode's
   frequency relative to omega_ref.
2. The twin barges with the seed's beams (cases/twin_barges_beams.toml): zero modes of K_c for
   hinged, C = 1e12 and rigid joints, and the distance of the rigid-beam response from the
   catamaran barge of cases/catamaran_tow.toml.

The same figures go to validation/out/connectors_penalty.json (validation/figures_out.py).
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import write_figures  # noqa: E402

from simcat.app.loader import case_from_dict, load_case  # noqa: E402
from simcat.case import with_overrides  # noqa: E402
from simcat.connectors import build_connectors  # noqa: E402
from simcat.connectors.case import ConnectorSpec  # noqa: E402
from simcat.conventions import dof_names, point_transform  # noqa: E402
from simcat.hydro.bodies import body_matrices, configuration_bodies  # noqa: E402

OMEGA = np.linspace(0.2, 2.0, 19)


def database(case, configuration=None, omega=OMEGA):
    bodies = configuration_bodies(case, configuration)
    mass, stiffness = body_matrices(bodies, rho=case.environment.rho, g=case.environment.g)
    return SimpleNamespace(dof_names=tuple(n for b in bodies for n in dof_names(b.name)),
                           bodies=tuple(b.info() for b in bodies), mass_matrix=mass,
                           hydrostatic_stiffness=stiffness, omega=omega)


def newman_hinge() -> dict:
    case = load_case(ROOT / "cases" / "newman_hinged_barges.toml")
    db = database(case)
    point, axis = np.zeros(3), np.array([0.0, 1.0, 0.0])
    names = [b.name for b in db.bodies]
    i_fore, i_aft = names.index("fore"), names.index("aft")
    G = np.zeros((12, 7))
    for i, b in enumerate(db.bodies):
        G[6 * i:6 * i + 6, :6] = point_transform(b.reference_point - point)
    s = slice(6 * i_aft, 6 * i_aft + 6)
    G[s, 6] = point_transform(db.bodies[i_aft].reference_point - point) @ np.r_[0, 0, 0, axis]
    M, C = db.mass_matrix, db.hydrostatic_stiffness
    B = 0.1 * M
    rng = np.random.default_rng(0)
    force = rng.normal(size=12) * 1e6 + 1j * rng.normal(size=12) * 1e6
    print("1. Newman's hinged barges: penalty hinge vs exact elimination, omega 0.2-2 rad/s")
    print(f"   {'penalty':>8s} {'max rel. error':>15s} {'penalty freq / omega_ref':>26s}")
    figures = {}
    for penalty in (1e3, 1e4, 1e5, 1e6, 1e7, 1e8):
        spec = ConnectorSpec(name="hinge", kind="hinge", file="-", key="-",
                             bodies=(names[i_fore], names[i_aft]), point=point, axis=axis, penalty=penalty)
        conn = build_connectors([spec], db)
        err = 0.0
        for w in OMEGA:
            Z = -w**2 * M - 1j * w * B + C
            x = np.linalg.solve(Z + conn.stiffness, force)
            x_exact = G @ np.linalg.solve(G.T @ Z @ G, G.T @ force)
            err = max(err, np.linalg.norm(x - x_exact) / np.linalg.norm(x_exact))
        # Highest natural frequency of the penalised system against omega_ref.
        lam = np.linalg.eigvals(np.linalg.solve(M, C + conn.stiffness)).real
        ratio = np.sqrt(lam.max()) / OMEGA.max()
        print(f"   {penalty:8.0e} {err:15.2e} {ratio:26.0f}")
        figures[f"{penalty:.0e}".replace("e+0", "e")] = {"error": float(err), "frequency_ratio": float(ratio)}
    return figures


def twin_beams() -> dict:
    cat = load_case(ROOT / "cases" / "catamaran_tow.toml")
    twin, group = database(cat, "twin"), database(cat, "catamaran")
    case = load_case(ROOT / "cases" / "twin_barges_beams.toml")

    def variant(value):
        overrides = {f"connectors[{i}].joints[0].rotational_stiffness": value for i in range(2)}
        return case_from_dict(with_overrides(case.raw, overrides), path=case.path).stages.connectors

    ref = group.bodies[0].reference_point
    G = np.vstack([point_transform(b.reference_point - ref) for b in twin.bodies])
    force = np.random.default_rng(1).normal(size=12) * 1e6
    print("2. Twin barges + two beams (seed Ch. 4), static+inertial response vs the catamaran barge")
    print(f"   {'joint':>22s} {'zero modes of K_c':>18s} {'max rel. distance from catamaran':>34s}")
    figures = {}
    for key, label, value in (("hinged", "C = 0 (hinged)", [0.0, "rigid", "rigid"]),
                              ("c1e12", "C = 1e12 N m/rad", [1.0e12, "rigid", "rigid"]),
                              ("rigid", "rigid", ["rigid"] * 3)):
        specs = variant(value)
        on_twin, on_group = build_connectors(specs, twin), build_connectors(specs, group)
        K = on_twin.stiffness
        d = 1 / np.sqrt(np.diag(K))
        w = np.linalg.eigvalsh(K * d[:, None] * d[None, :])
        zeros = int(np.sum(w < 1e-11 * w[-1]))
        dist = 0.0
        for om in OMEGA[:-4]:
            zt = -om**2 * (twin.mass_matrix + on_twin.mass) + twin.hydrostatic_stiffness + K
            zg = -om**2 * (group.mass_matrix + on_group.mass) + group.hydrostatic_stiffness + on_group.stiffness
            x = np.linalg.solve(zt, force)
            dist = max(dist, np.linalg.norm(x - G @ np.linalg.solve(zg, G.T @ force)) / np.linalg.norm(x))
        print(f"   {label:>22s} {zeros:18d} {dist:34.2e}")
        figures[key] = {"zero_modes": zeros, "distance_from_catamaran": float(dist)}
    c44 = twin.hydrostatic_stiffness[3, 3]
    print(f"   roll hydrostatic stiffness of one barge: {c44:.3e} N m/rad; 1e12 / C44 = {1e12 / c44:.0f}")
    figures["c44"] = float(c44)
    return figures


if __name__ == "__main__":
    path = write_figures(__file__, {"hinge": newman_hinge(), "beams": twin_beams()})
    print(f"wrote {path}")

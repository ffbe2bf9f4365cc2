"""Validation case of the seed's Ch. 4 (docs/validation.md): the twin barges tied by two
horizontal beams (cases/twin_barges_beams.toml), rigid vs hinged middle joints and the EI sweep.

The seed's figures (Fig. 16-17) are lost and its text gives no number, only statements: with
rigid joints "the twin barges move like one body"; with hinged joints "barge 1 experiences much
larger roll amplitudes" and the barges "still have the same sway motions"; "larger bending
stiffness is found to reduce the heave motions". The references are therefore the limits the
statements describe, solved from the same BEM database without the connector model:

- rigid joints: the two barges as one rigid body, X_s = T xi (T the two 6x6 point transforms
  from the pair's centre of gravity), solved as (T^T H T) xi = T^T F;
- hinged joints, EI -> inf: the exact linkage, rigid beam halves clamped to their barges and
  pinned about x at the middle (the middle nodes share translations and the rotations about y
  and z): X_s = N q with N the null space of those ten constraint rows (7 DOFs), solved as
  (N^T H N) q = N^T F.

Both are exact kinematic models of the connection the seed describes, built here from the
database's impedance H (no connector code), so the comparison tests simcat's beam elements,
joints and static condensation (simcat.connectors), not the BEM.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .core import Check, Outcome, register, save_figure
from .seed import shipped

SWAY, HEAVE, ROLL = 1, 2, 3
BEAM_X, JOINT_Z = (-22.86, 22.86), 2.1   # the beams' x and the joints' height [m] (the case file)


def _both(key: str, value: object) -> dict[str, object]:
    return {f"connectors[0].{key}": value, f"connectors[1].{key}": value}


def _variant(base, overrides: dict[str, object]):
    from ...case import with_overrides
    from ..loader import case_from_dict

    raw = {k: v for k, v in base.raw.items() if k not in ("variants", "sweeps")}
    return case_from_dict(with_overrides(raw, overrides), path=base.path)


def _solve(h: np.ndarray, force: np.ndarray, basis: np.ndarray | None = None) -> np.ndarray:
    """Motions (nw, n) of H X = F, or with X = basis q restricted to the basis' span."""
    if basis is None:
        return np.linalg.solve(h, force[..., None])[..., 0]
    hq = np.einsum("ip,wij,jq->wpq", basis, h, basis)
    q = np.linalg.solve(hq, (force @ basis)[..., None])[..., 0]
    return q @ basis.T


def rigid_basis(db) -> np.ndarray:
    """T (12, 6): both barges' motions per unit rigid motion of the pair about its mean
    reference point."""
    from ...conventions import point_transform

    refs = [np.asarray(b.reference_point, dtype=float) for b in db.bodies]
    centre = np.mean(refs, axis=0)
    return np.vstack([point_transform(r - centre) for r in refs])


def linkage_basis(db) -> np.ndarray:
    """N (12, 7): the motions the hinged rigid-beam linkage allows (module docstring)."""
    from ...conventions import point_transform

    p1, p2 = (np.asarray(b.reference_point, dtype=float) for b in db.bodies)
    rows = []
    for x in BEAM_X:
        mid = np.array([x, 0.0, JOINT_Z])
        rows.append(np.hstack([point_transform(mid - p1), -point_transform(mid - p2)])[[0, 1, 2, 4, 5]])
    _, s, vt = np.linalg.svd(np.vstack(rows))
    rank = int(np.sum(s > 1e-9 * s[0]))
    return vt[rank:].T


def twin_beam_motions(case, db) -> dict[str, np.ndarray]:
    """Motions (nw, 12) in the first heading of the connected and reference models.

    The extra damping of every model is the free barges' (``fraction_of_critical`` of each
    barge's own roll stiffness; with the connectors passed it would differ only by the beams'
    condensed mass, since connectors between bodies do not count in the critical damping).
    """
    from ...connectors import build_connectors
    from ...freqdomain.solve import extra_damping, impedance_matrix

    b_v = extra_damping(case, db)
    force = db.excitation_force[0]
    free = impedance_matrix(db, None, extra_damping=b_v)

    def connected(c) -> np.ndarray:
        return _solve(impedance_matrix(db, build_connectors(c.stages.connectors, db), extra_damping=b_v), force)

    out = {"free": _solve(free, force), "hinged": connected(case),
           "hinged_massless": connected(_variant(case, _both("mass_per_length", 0.0))),
           "rigid": connected(_variant(case, _both("joints[0].rotational_stiffness", [1.0e12, "rigid", "rigid"]))),
           "one_body": _solve(free, force, rigid_basis(db)),
           "linkage": _solve(free, force, linkage_basis(db))}
    for ei in (1e16, 1e18):
        out[f"hinged_EI_{ei:.0e}"] = connected(_variant(case, _both("bending_stiffness", ei)))
    return out


def _max_over_peak(a: np.ndarray, b: np.ndarray, dofs: tuple[int, ...]) -> tuple[float, int]:
    errs = [float(np.abs(a[:, d] - b[:, d]).max() / np.abs(b[:, d]).max()) for d in dofs]
    return max(errs), dofs[int(np.argmax(errs))]


@register("twin_barges_beams", "seed Ch. 4: twin barges with two beams, rigid joints against one "
          "rigid body, hinged joints against the exact linkage, the seed's statements")
def twin_barges_beams(quick: bool, out: Path) -> Outcome:
    from ...hydro.bem import solve_case

    coarse: dict[str, dict] = {"mesh": {"panel_size": 6.0, "lid": False, "symmetry": True},
              "hydrodynamics": {"omega": {"start": 0.3, "stop": 1.4, "num": 45}, "headings": [90.0],
                                "infinite_frequency": False}} if quick else {}
    case = shipped("twin_barges_beams", **coarse)
    db = solve_case(case)
    x = twin_beam_motions(case, db)
    dofs = (SWAY, HEAVE, ROLL, 6 + SWAY, 6 + HEAVE, 6 + ROLL)
    names = {SWAY: "sway", HEAVE: "heave", ROLL: "roll"}
    checks = []
    err, d = _max_over_peak(x["rigid"], x["one_body"], dofs)
    # C = 1e12 N m/rad is 680 x a barge's own roll stiffness (1.48e9): the joint's compliance
    # leaves a relative roll of about 1/680 of the roll (measured 2.7e-4 of the peak)
    checks.append(Check("rigid_vs_one_body", float(np.abs(x["rigid"][:, d]).max()),
                        float(np.abs(x["one_body"][:, d]).max()),
                        "one rigid body of both barges (T^T H T) from the same database; the seed: "
                        "'the twin barges move like one body'", err, 1.5e-3, "max/peak",
                        f"barge{1 + d // 6} {names[d % 6]} per m"))
    err, d = _max_over_peak(x["hinged_massless"], x["linkage"], dofs)
    # the beams' finite EA and GJ: measured 2.0e-4 of the peak (6 m panels); with the seed's
    # 10 kg/m of beam the massless linkage differs by 1.8e-3 (the beam's mass is not in it)
    checks.append(Check("hinged_vs_linkage", float(np.abs(x["hinged_massless"][:, d]).max()),
                        float(np.abs(x["linkage"][:, d]).max()),
                        "rigid beam halves pinned about x at the middle (N^T H N), the EI -> inf "
                        "limit; massless beams", err, 1e-3, "max/peak", f"barge{1 + d // 6} {names[d % 6]} per m"))
    roll_h, roll_r = np.abs(x["hinged"][:, ROLL]).max(), np.abs(x["rigid"][:, ROLL]).max()
    checks.append(Check("rigid_over_hinged_roll", float(roll_r), float(roll_h),
                        "the seed Ch. 4: 'the hinged connection results in that the barge 1 "
                        "experiences much larger roll amplitudes' (ratio of the peaks < 1)",
                        float(roll_r / roll_h), 1.0, "ratio", "rad/m"))
    deck = [x["hinged"][:, b + SWAY] - (JOINT_Z - db.bodies[i].reference_point[2]) * x["hinged"][:, b + ROLL]
            for i, b in enumerate((0, 6))]
    checks.append(Check("hinged_same_sway", float(np.abs(deck[0]).max()), float(np.abs(deck[1]).max()),
                        "the seed Ch. 4: hinged, the barges 'still have the same sway motions' (at the "
                        "joints' height, where the linkage ties them)",
                        float(np.abs(deck[0] - deck[1]).max() / np.abs(deck[1]).max()), 1e-3, "max/peak", "m/m"))
    return Outcome(checks, _figure(db, x, case, out), _notes(x))


def _figure(db, x: dict[str, np.ndarray], case, out: Path) -> str:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    styles = {"free": ("k:", "free"), "hinged": ("b-", "hinged, EI 1e20"),
              "hinged_EI_1e+16": ("c--", "hinged, EI 1e16"), "linkage": ("bo", "linkage (EI -> inf)"),
              "rigid": ("r-", "rigid, C 1e12"), "one_body": ("rs", "one rigid body")}
    for ax, (dof, label, scale) in zip(axes, ((SWAY, "sway [m/m]", 1.0), (HEAVE, "heave [m/m]", 1.0),
                                              (ROLL, "roll [deg/m]", np.rad2deg(1.0))), strict=True):
        for key, (style, lab) in styles.items():
            ax.plot(db.omega, np.abs(x[key][:, dof]) * scale, style, ms=3, mfc="none", label=lab)
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel(f"barge1 {label}")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"twin barges with two beams, beam seas, {case.mesh.panel_size:g} m panels")
    return save_figure(fig, out, "twin_barges_beams")


def _notes(x: dict[str, np.ndarray]) -> str:
    def peak(key: str, dof: int) -> float:
        return float(np.abs(x[key][:, dof]).max())

    heave = {k: peak(k, HEAVE) for k in ("free", "hinged_EI_1e+16", "hinged_EI_1e+18", "hinged")}
    return ("The seed gives no number for Ch. 4 (Fig. 15-17 are lost): the checks are the "
            "limits its statements describe. Peak barge1 roll: free "
            f"{np.rad2deg(peak('free', ROLL)):.2f}, hinged {np.rad2deg(peak('hinged', ROLL)):.2f}, "
            f"rigid {np.rad2deg(peak('rigid', ROLL)):.2f} deg/m. Not reproduced: 'larger bending "
            "stiffness reduces the heave motions' and 'adding the beams reduces the heave': peak barge1 heave "
            + ", ".join(f"{k} {v:.3f}" for k, v in heave.items())
            + " m/m: the seed's EI range (1e16-1e20 N m^2) is rigid beside the barges' heave "
            "stiffness (a half beam's 3 EI / a^3 = 3.5e12 N/m at 1e16 against rho g A_wp = 2.5e7 N/m), "
            "so simcat's heave does not move with EI (nor could the seed's, with the same model). "
            "The extra damping is the free barges' 5 % of critical in roll; the case's own "
            "fraction_of_critical, taken with the connectors' roll stiffness in k_44 "
            "(simcat.freqdomain.extra_damping), is about 1.7e5 times larger and removes the roll "
            "(hinged and rigid then both about 0.002 deg/m): the seed's roll statement would fail.")

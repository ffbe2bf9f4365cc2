"""Validation cases of the mean drift on a floating body and of the gap lid's calibration
(docs/validation.md).

- ``drift_hemisphere``: a freely floating hemisphere through simcat's case loader, BEM
  (``mean_drift = true``) and RAOs: the mean drift by pressure integration and by the control
  surface against the far field (Maruo's formula on Capytaine's Kochin functions, an
  independent method: it needs only the far-field radiated and diffracted waves, not the hull
  pressure nor the flow near the body); heave, by pressure integration against the control
  surface. All three are computed by simcat and Capytaine: the reference is independent in
  method, not in code (said so in the report).
- ``gap_lid_calibration``: two boxes with a damping lid on their gap, ``gap_lid =
  {damping_ratio = 0.12}``: the pipeline's calibration sweep and the eps it chooses; the
  piston mode's damping ratio measured on the database solved at that eps against the target,
  and the sweep's slope d zeta / d eps against 1/2, the lid's closed form
  omega^2 (1 + i eps) = omega_0^2 (zeta = eps / 2 when the lid carries all of the mode's
  free-surface restoring).
"""

from __future__ import annotations

import tempfile
import textwrap
from pathlib import Path

import numpy as np

from .closed_forms import RHO, G, _case, _env, hemisphere_mesh, write_gdf
from .core import Check, Outcome, curve_check, register, save_figure

DRIFT_OMEGA = (0.8, 1.1, 1.4, 1.7, 2.0)   # [rad/s]: K = omega^2 R / g = 0.33 to 2.0, R = 5 m


def hemisphere_drift(n_polar: int, n_azimuth: int, out: Path, *, heading: float = 30.0) -> dict:
    """The mean drift of a freely floating hemisphere R = 5 m (mass = displacement, G at
    z = -3R/8), by the three methods, in rho g R units [N/m^2 / (rho g R)].

    Returns
    -------
    dict
        ``pressure``, ``control_surface`` (nw, 6) and ``far_field`` (nw, 3: surge, sway, yaw),
        ``omega`` and ``panels``.
    """
    from ...freqdomain import extra_damping, solve_rao
    from ...hydro.bem import solve_case

    R = 5.0
    mesh = hemisphere_mesh(R, n_polar, n_azimuth)
    gdf = out / f"drift_hemisphere_{len(mesh.faces)}.gdf"
    write_gdf(mesh, gdf)
    raw = {"name": "validate_drift_hemisphere", "environment": _env(),
           "bodies": [{"name": "h", "hull": {"type": "mesh", "file": str(gdf), "format": "gdf"},
                       "center_of_gravity": [0.0, 0.0, -3 * R / 8], "radii_of_gyration": [2.0, 2.0, 2.0],
                       "mass": "displacement"}],
           "mesh": {"panel_size": 2 * np.pi * R / n_azimuth, "symmetry": True},
           "hydrodynamics": {"omega": list(DRIFT_OMEGA), "headings": [heading], "mean_drift": True}}
    case = _case(raw, out)
    try:
        db = solve_case(case)
    finally:
        gdf.unlink(missing_ok=True)
    rao = solve_rao(db, extra_damping=extra_damping(case, db))
    scale = RHO * G * R
    if rao.mean_drift_pressure is None or rao.mean_drift_control_surface is None or rao.mean_drift_far_field is None:
        raise ValueError("the hemisphere's RAOs carry no mean drift (mean_drift = true was not applied)")
    return {"pressure": rao.mean_drift_pressure[0] / scale,
            "control_surface": rao.mean_drift_control_surface[0] / scale,
            "far_field": rao.mean_drift_far_field[0] / scale, "omega": np.asarray(db.omega),
            "panels": len(mesh.faces)}


@register("drift_hemisphere", "floating hemisphere, mean drift: pressure integration and control "
          "surface against the far field (Kochin), heave pressure integration against the control surface")
def drift_hemisphere(quick: bool, out: Path) -> Outcome:
    n_polar, n_az = (8, 32) if quick else (12, 48)
    r = hemisphere_drift(n_polar, n_az, out)
    pi, cs, ff = r["pressure"], r["control_surface"], r["far_field"]
    horizontal = np.abs(ff[:, :2]).max()
    far = "far field (Maruo, Capytaine's Kochin functions): simcat-internal, an independent method"
    # measured, worst of surge and sway over 0.8-2.0 rad/s, / the largest far-field force:
    # control surface 1.2 % (256 panels), 0.6 % (576), 0.3 % (1024); pressure integration
    # 5.1 % (256), 3.7 % (576), 2.9 % (1024): O(h) (docs/drift.md). Tolerances: about 1.5 to
    # 2.5 x the mesh's measured error.
    tol_cs, tol_pi, tol_heave = (0.025, 0.08, 0.05) if quick else (0.015, 0.06, 0.04)
    checks = [curve_check("surge_sway_control_surface", cs[:, :2].ravel(), ff[:, :2].ravel(), source=far,
                          tolerance=tol_cs, unit="(rho g R)", scale=horizontal),
              curve_check("surge_sway_pressure", pi[:, :2].ravel(), ff[:, :2].ravel(), source=far,
                          tolerance=tol_pi, unit="(rho g R)", scale=horizontal),
              # heave: no far-field formula; the two near-field methods share the first-order
              # solution; measured 2.4 % (256), 1.8 % (576), 2.5 % (1024) of the largest heave drift
              curve_check("heave_pressure_vs_control_surface", pi[:, 2], cs[:, 2], tolerance=tol_heave,
                          source="the control surface's heave (its free surface inside included): "
                                 "simcat-internal", unit="(rho g R)")]
    yaw_peak = float(np.abs(cs[:, 5]).max() / 5.0)       # moment / (rho g R^2), R = 5 m
    yaw = yaw_peak / float(horizontal)
    # an axisymmetric body has no yaw drift: the control surface's (an artefact of its box and
    # the panels) measured 1.4 % (256), 0.7 % (576), 0.4 % (1024) of the largest force times R
    checks.append(Check("yaw_control_surface", yaw_peak, 0.0,
                        "exact: no yaw moment on an axisymmetric body", yaw, 0.03, "abs/(F R)", "(rho g R^2)"))
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    w = r["omega"]
    for k, lab in ((0, "surge"), (1, "sway")):
        a1.plot(w, ff[:, k], "k-o", ms=4, label=f"{lab} far field" if k == 0 else "far field")
        a1.plot(w, cs[:, k], "b--s", ms=4, mfc="none", label="control surface" if k == 0 else None)
        a1.plot(w, pi[:, k], "r:^", ms=4, mfc="none", label="pressure integration" if k == 0 else None)
    a1.set_xlabel("omega [rad/s]")
    a1.set_ylabel("mean drift / (rho g R A^2)")
    a1.set_title("surge (upper) and sway, waves at 30 deg")
    a1.legend(fontsize=7)
    a2.plot(w, cs[:, 2], "b--s", mfc="none", label="control surface")
    a2.plot(w, pi[:, 2], "r:^", mfc="none", label="pressure integration")
    a2.set_xlabel("omega [rad/s]")
    a2.set_ylabel("heave drift / (rho g R A^2)")
    a2.legend(fontsize=7)
    fig.suptitle(f"freely floating hemisphere R = 5 m, {r['panels']} panels")
    notes = ("No published table of a floating hemisphere's drift was found: the far field "
             "(momentum flux at infinity from the Kochin functions) is the reference, a method "
             "independent of the hull pressure but computed by the same BEM solution; the heave "
             "drift has no far-field formula and is compared between the two near-field methods.")
    return Outcome(checks, save_figure(fig, out, "drift_hemisphere"), notes)


LID_CASE = """
name = "validate_gap_lid"
[environment]
water_depth = "infinite"
[mesh]
panel_size = {panel}
gap_lid = {{damping_ratio = {target}}}
[hydrodynamics]
omega = {{start = 2.3, stop = 3.5, num = {num}}}
headings = [90.0]
infinite_frequency = false
[[bodies]]
name = "b1"
hull = {{type = "box", length = 4.0, beam = 2.0, draft = 1.0}}
position = [0.0, -1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
[[bodies]]
name = "b2"
hull = {{type = "box", length = 4.0, beam = 2.0, draft = 1.0}}
position = [0.0, 1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
"""


def lid_calibration(panel: float, num: int, target: float, folder: Path) -> dict:
    """Calibrate the lid of two 4 x 2 x 1 m boxes 0.6 m apart for the piston mode's damping
    ratio ``target``, through the pipeline, and measure that ratio at the chosen eps.

    Returns
    -------
    dict
        ``epsilon`` (chosen), ``zeta`` (measured at it), the sweep's ``epsilons``, ``zetas``,
        its ``slope`` d zeta / d eps (least squares), ``omega`` and the gap elevation ``eta``
        (nw,) at the probe the calibration used, at the chosen eps.
    """
    from ...freqdomain.gap import mode_damping
    from ..loader import load_case
    from ..pipeline import Pipeline

    path = folder / "validate_gap_lid.toml"
    path.write_text(textwrap.dedent(LID_CASE.format(panel=panel, target=target, num=num)))
    p = Pipeline(load_case(path), folder / "results.h5")
    db = p.database()
    cal = p.calibrations["main"]
    kp = db.probe_names.index(cal.probe)
    if db.diffraction_elevation is None:
        raise ValueError("the calibrated database has no probe elevation")
    eta = db.diffraction_elevation[0, :, kp]
    m = mode_damping(db.omega, eta, near=cal.omega_n[0])
    slope = float(np.polyfit(cal.epsilons, cal.zetas, 1)[0])
    return {"epsilon": float(cal.epsilon), "zeta": float(m.zeta), "epsilons": cal.epsilons,
            "zetas": cal.zetas, "slope": slope, "omega": np.asarray(db.omega), "eta": eta}


@register("gap_lid_calibration", "two boxes with a damping lid on the gap: the eps calibrated for a "
          "piston-mode damping ratio of 0.12 reproduces it; d zeta / d eps against 1/2")
def gap_lid_calibration(quick: bool, out: Path) -> Outcome:
    target = 0.12
    with tempfile.TemporaryDirectory(prefix="simcat-validate-lid-") as tmp:
        r = lid_calibration(0.5 if quick else 0.35, 17 if quick else 25, target, Path(tmp))
    checks = [
        # the line zeta_0 + s eps is drawn on eps <= 0.05 and extrapolated to the chosen eps
        # (0.16 here): measured 0.121 for 0.12 on 0.5 m panels (tests/test_gap_lid_target.py)
        Check("calibrated_damping_ratio", r["zeta"], target,
              "the target damping_ratio (the calibration's round trip, measured on the database "
              "solved at the chosen eps)", abs(r["zeta"] / target - 1), 0.03, "rel", ""),
        # the lid carries the gap's share of the mode's restoring only, and the mode's shape moves
        # with eps: measured 0.47 here, 0.58 and 0.53 on the shipped twin barges (docs/freqdomain.md)
        Check("lid_slope", r["slope"], 0.5,
              "closed form of a lid carrying all of the mode's free-surface restoring: "
              "omega^2 (1 + i eps) = omega_0^2, zeta = eps / 2", abs(r["slope"] / 0.5 - 1), 0.2, "rel", "")]
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    eps = np.array(r["epsilons"])
    a1.plot(eps, r["zetas"], "ko", label="calibration sweep")
    line = np.linspace(0.0, max(r["epsilon"], eps.max()) * 1.05, 20)
    fit = np.polyfit(eps, r["zetas"], 1)
    a1.plot(line, np.polyval(fit, line), "k--", lw=0.8, label=f"zeta_0 + {fit[0]:.2f} eps")
    a1.plot(line, fit[1] + 0.5 * line, "g:", label="zeta_0 + eps / 2")
    a1.plot([r["epsilon"]], [r["zeta"]], "r*", ms=10, label=f"chosen eps {r['epsilon']:.3f}")
    a1.axhline(target, color="r", lw=0.6)
    a1.set_xlabel("eps")
    a1.set_ylabel("piston mode damping ratio")
    a1.legend(fontsize=7)
    a2.plot(r["omega"], np.abs(r["eta"]), "b-o", ms=3)
    a2.set_xlabel("omega [rad/s]")
    a2.set_ylabel("|eta / A| at the gap's centre (hulls fixed)")
    a2.set_title(f"at the chosen eps, zeta = {r['zeta']:.3f}")
    notes = ("The reference of the damping ratio is the target itself: the check is that the "
             "calibrated eps, solved, reproduces it. No published damping of this small gap "
             "exists; the seed's Ch. 3 gives none either.")
    return Outcome(checks, save_figure(fig, out, "gap_lid_calibration"), notes)

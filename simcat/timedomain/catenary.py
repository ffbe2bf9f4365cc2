"""The elastic catenary in closed form: a line of uniform submerged weight w [N/m], axial
stiffness EA [N] and unstretched length L [m] hung between an anchor and a fairlead a horizontal
distance x [m] and a height h [m] above it, lying on a frictionless seabed where it touches
down (Irvine 1981, Cable Structures, Eqs. 2.41-2.42; the seabed form as in MAP and MoorPy's
catenary, for the anchor on the seabed). H and V are the fairlead's horizontal and vertical
tension [N]; with V >= w L the line is suspended whole:

    x = H/w [asinh(V/H) - asinh((V - wL)/H)] + H L / EA
    h = H/w [sqrt(1 + (V/H)^2) - sqrt(1 + ((V - wL)/H)^2)] + (V L - w L^2 / 2) / EA

and with V < w L a length L_b = L - V/w rests on the seabed:

    x = L_b + H/w asinh(V/H) + H L / EA
    h = H/w [sqrt(1 + (V/H)^2) - 1] + V^2 / (2 EA w)
"""

from __future__ import annotations

import numpy as np
import scipy.optimize


def catenary_span(horizontal: float, vertical: float, *, length: float, weight: float,
                  ea: float, seabed: bool = True) -> tuple[float, float]:
    """(x, h) [m] of the fairlead relative to the anchor for tensions H, V [N] there
    (``seabed = False``: no seabed under the line, the suspended form for any V)."""
    h_, v, w, el = float(horizontal), float(vertical), float(weight), float(length)
    if v >= w * el or not seabed:
        va = v - w * el
        x = h_ / w * (np.arcsinh(v / h_) - np.arcsinh(va / h_)) + h_ * el / ea
        z = h_ / w * (np.hypot(1.0, v / h_) - np.hypot(1.0, va / h_)) + (v * el - w * el ** 2 / 2) / ea
    else:
        lb = el - v / w
        x = lb + h_ / w * np.arcsinh(v / h_) + h_ * el / ea
        z = h_ / w * (np.hypot(1.0, v / h_) - 1.0) + v ** 2 / (2 * ea * w)
    return float(x), float(z)


def catenary_tension(span: float, height: float, *, length: float, weight: float, ea: float,
                     seabed: bool = True) -> tuple[float, float]:
    """(H, V) [N] at the fairlead of a line whose fairlead stands ``span`` [m] horizontally
    from and ``height`` [m] above its anchor (anchor on the seabed); solved from
    :func:`catenary_span` by Newton's method (scipy's ``fsolve``, from a slack start and, if
    that fails, a taut one) to 1e-8 of the length."""
    w = float(weight)

    def residual(q: np.ndarray) -> np.ndarray:
        x, z = catenary_span(np.exp(q[0]), q[1], length=length, weight=w, ea=ea, seabed=seabed)
        return np.array([x - span, z - height]) / length

    # starts: a slack guess (H from a tenth of the weight, V from the hung weight), then a
    # taut one (the elastic bar's tension along the chord, the weight shared by the ends)
    chord = float(np.hypot(span, height))
    taut = max(ea * (chord - length) / length, w * length)
    guesses = (np.array([np.log(max(w * length * 0.1, 1.0)),
                         w * min(height * 1.2, length) if seabed else w * length / 2 + w * height / 2]),
               np.array([np.log(max(taut * span / chord, 1.0)), taut * height / chord + w * length / 2]))
    msg = ""
    for guess in guesses:
        # fsolve may stop short of xtol on a taut line (V barely moves the ends) yet within
        # the tolerance: the residual decides
        sol, info, ok, msg = scipy.optimize.fsolve(residual, guess, full_output=True, xtol=1e-12)
        if np.all(np.isfinite(sol)) and np.max(np.abs(residual(sol))) <= 1e-8:
            return float(np.exp(sol[0])), float(sol[1])
    raise ValueError(f"catenary not solved for span {span} m, height {height} m: {msg}")


def end_forces(point_a: np.ndarray, point_b: np.ndarray, *, length: float, weight: float,
               ea: float, seabed: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Forces [N] of a line on its ends a (anchor or first end) and b (fairlead), global frame,
    z up: on b the horizontal tension H towards a and V down; on a H towards b and
    w L - V down (``seabed``: the part on the seabed carries its own weight, a is the anchor)."""
    a, b = np.asarray(point_a, dtype=float), np.asarray(point_b, dtype=float)
    if abs(weight) * length < 1e-9 * ea:
        # weightless in water (a neutrally buoyant rope): an elastic bar, taut beyond its length
        chord = b - a
        dist = float(np.linalg.norm(chord))
        tension = max(ea * (dist - length) / length, 0.0)
        return tension * chord / dist, -tension * chord / dist
    d = b[:2] - a[:2]
    x = float(np.hypot(*d))
    e = np.concatenate((d / x, [0.0])) if x > 0 else np.zeros(3)
    h_, v = catenary_tension(x, float(b[2] - a[2]), length=length, weight=weight, ea=ea,
                             seabed=seabed)
    on_b = -h_ * e - np.array([0.0, 0.0, v])
    v_a = max(weight * length - v, 0.0) if seabed else weight * length - v
    on_a = h_ * e - np.array([0.0, 0.0, v_a if not seabed else 0.0])
    return on_a, on_b

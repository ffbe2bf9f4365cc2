"""Line dynamics where they should show: a snap load in a slack-taut line (MoorDyn's lumped
mass) peaks above the quasi-static tension of the elastic catenary at the same fairlead
positions, while a slow motion of the same line follows the catenary."""

from __future__ import annotations

import numpy as np
import pytest
from test_moorings import RHO, G, _db

from simcat.timedomain.catenary import end_forces
from simcat.timedomain.mooring_system import MooringElement, build_systems
from simcat.timedomain.moorings import LineType, MooringSpec

pytest.importorskip("moordyn")

DEPTH = 50.0
ANCHOR = np.array([-30.0, 0.0, -DEPTH])
FAIRLEAD = np.array([0.0, 0.0, -2.0])
ROPE = LineType(diameter=0.08, mass_per_length=60.0, ea=2e8, damping_ratio=0.8, cd=1.2, ca=1.0,
                cd_axial=0.2, ca_axial=0.0)
LENGTH = float(np.linalg.norm(FAIRLEAD - ANCHOR)) + 0.5     # 0.5 m longer than its chord


def _tensions(period: float, cycles: int, amplitude: float = 1.0, dt: float = 0.05):
    """The fairlead moved in surge, x = a sin(2 pi t / T) (away from the anchor for x > 0):
    (MoorDyn's fairlead tension, the catenary's quasi-static one) [N] after the first cycle."""
    spec = MooringSpec(name="rope", kind="line", body="earth", point=ANCHOR, body_b="b",
                       point_b=FAIRLEAD, line_type=ROPE, length=LENGTH, segments=20)
    element = MooringElement(build_systems((spec,), _db(), water_depth=DEPTH, rho=RHO, g=G))
    t = np.arange(0.0, cycles * period + dt / 2, dt)
    x = np.zeros((len(t), 6))
    v = np.zeros((len(t), 6))
    x[:, 0] = amplitude * np.sin(2 * np.pi * t / period)
    v[:, 0] = amplitude * 2 * np.pi / period * np.cos(2 * np.pi * t / period)
    try:
        element(0.0, x[0], v[0])
        for k in range(1, len(t)):
            element.accept(t[k], x[k], v[k])
        _, dynamic = element.tension_record()
    finally:
        element.close()
    w = ROPE.wet_weight(RHO, G)
    static = np.array([np.linalg.norm(end_forces(ANCHOR, FAIRLEAD + xk[:3], length=LENGTH,
                                                 weight=w, ea=ROPE.ea)[1]) for xk in x])
    tail = t >= period
    return dynamic[tail, 0], static[tail]


def test_snap_load_peaks_above_the_quasi_static_tension() -> None:
    """A 3-s surge of 1 m: the rope goes slack (its tension below a tenth of the catenary's
    least) and is snatched taut; the peak exceeds the quasi-static peak by more than 20 %
    (measured 42 %): the line's own dynamics, which a quasi-static model would not give."""
    dynamic, static = _tensions(3.0, 4)
    assert dynamic.min() < 0.1 * static.min()
    assert dynamic.max() > 1.2 * static.max()


def test_slow_motion_follows_the_quasi_static_tension() -> None:
    """The same rope moved over 60 s: MoorDyn's tension follows the elastic catenary's, peak
    and least within 2 % (measured 0.3 %; the lumped-mass discretisation's 1 %)."""
    dynamic, static = _tensions(60.0, 2)
    assert dynamic.max() == pytest.approx(static.max(), rel=0.02)
    assert dynamic.min() == pytest.approx(static.min(), rel=0.02)

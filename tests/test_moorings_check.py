"""``simcat check`` with the lines: the time domain runs MoorDyn's lines on the general path
from their static equilibrium, the frequency domain adds their linearised stiffness K_lin."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from test_moorings_statics import _moored_synthetic

from simcat.post.check import regular_checks
from simcat.timedomain.case import CheckSpec
from simcat.timedomain.mooring_system import moored_elements
from simcat.timedomain.moorings import LineType, MooringSpec
from simcat.timedomain.system import coupled_system

pytest.importorskip("moordyn")

# a taut synthetic rope (just heavier than water): stiff (EA / L), light (its inertia, about
# 2.5 t a line with added mass, is 3e-3 of its stiffness at 9 s), so quasi-static in waves
ROPE = LineType(diameter=0.1, mass_per_length=10.0, ea=5e7, damping_ratio=0.8, cd=1.2, ca=1.0,
                cd_axial=0.2, ca_axial=0.0)


def taut_ropes() -> list[MooringSpec]:
    """Four :data:`ROPE` lines, two on each body of the synthetic pair, 0.5 % short of their
    chords (anchors 100 m deep, 100 m fore and aft of the fairleads)."""
    lines = []
    for body, y in (("b1", -34.0), ("b2", 34.0)):
        for sx in (1, -1):
            a, f = np.array([sx * 120.0, y, -100.0]), np.array([sx * 20.0, y, -2.0])
            lines.append(MooringSpec(name=f"{body}{sx:+d}", kind="line", body="earth", point=a,
                                     body_b=body, point_b=f, line_type=ROPE,
                                     length=0.995 * float(np.linalg.norm(f - a)), segments=10))
    return lines


def test_check_with_taut_lines_passes_and_needs_their_stiffness() -> None:
    """The synthetic pair on four taut ropes (0.5 % short of their chords), beam sea of
    0.5 m at 9.2 s: every line of the check (MoorDyn's TD against the RAO with K_lin) within
    the check's tolerances (1 %, 2 deg; measured 2e-4); the same TD amplitudes against the
    RAO without K_lin miss by more than 2 % (measured 5.4 % in surge): the lines count."""
    system, _, case = _moored_synthetic()
    lines = taut_ropes()
    element = moored_elements(case, system, tuple(lines))
    conn = copy.copy(system.connectors)
    conn.stiffness = conn.stiffness + element.stiffness
    fd = coupled_system(system.db, conn, system.extra_damping, system.radiation)
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([9.0]), dt=0.1, regular_duration=450.0,
                     wave_height=0.5)
    rows = regular_checks(system, spec, elements=element, fd_system=fd)
    assert len(rows) > 20 and all(r.passed for r in rows), [r for r in rows if not r.passed]
    # the time domain's amplitudes against the RAO of the bodies without the lines' stiffness
    w = float(system.db.omega[np.argmin(np.abs(system.db.omega - 2 * np.pi / 9.0))])
    free = np.abs(system.frequency_response(np.array([w]), np.array([np.pi / 2]),
                                            reciprocal=True).motion[0, 0])
    td = {r.quantity.split(":")[0]: r.time_domain for r in rows
          if r.quantity.endswith(":amplitude") and r.test == rows[-1].test}
    miss = max(abs(td[d] / free[system.dof_names.index(d)] - 1) for d in td if d in system.dof_names)
    assert miss > 0.02

"""The case table of the frequency-domain stage: ``[frequency_domain]``.

``[frequency_domain]`` (its presence asks ``simcat run`` for the RAOs)::

    [frequency_domain]
    configurations = ["twin", "single", "catamaran"]   # default: every configuration
    figures = true                                       # PNGs under <output>/figures/
    plot_hulls = ["barge1"]                              # hulls the figures show (default: the first)
    gap_resonance = { body = "barge1", modes = 7 }       # optional: sloshing-mode analysis
    line_dynamics = true                                 # [[moorings]]: K_dyn, B_dyn from MoorDyn
    line_amplitude = 0.1                                 # their linearisation's rms motion [m]

``[[variants]]`` (the same analysis for other values of some parameters, the BEM done once)
is read by the application, :func:`simcat.app.loader.parse_variants`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..case import Case
from ..casefile import Table


@dataclass(frozen=True)
class GapResonanceSpec:
    """Which body's damping the gap-resonance analysis reads, and how many modes it seeks."""

    body: str
    modes: int = 7


@dataclass(frozen=True)
class FrequencyDomainSpec:
    """The ``[frequency_domain]`` table.

    Attributes
    ----------
    configurations : tuple of str
        Configurations to solve; the first of the case (the main one) always included.
    figures : bool
        Write the PNG figures.
    plot_hulls : tuple of str
        Hulls whose motions the figures show (default: the main configuration's first hull).
    gap_resonance : GapResonanceSpec or None
    line_dynamics : bool
        With ``[[moorings]]``: add the lines' dynamic stiffness and damping from MoorDyn beyond
        K_lin (:mod:`simcat.timedomain.mooring_dynamics`); False: K_lin alone.
    line_amplitude : float
        The root-mean-square fairlead motion the lines' dynamics are linearised at [m].
    """

    configurations: tuple[str, ...]
    figures: bool = True
    plot_hulls: tuple[str, ...] = ()
    gap_resonance: GapResonanceSpec | None = None
    line_dynamics: bool = True
    line_amplitude: float = 0.1


def _hulls_of(case: Case, member: str) -> tuple[str, ...]:
    for g in case.groups:
        if g.name == member:
            return g.members
    return (member,)


def parse_frequency_domain(t: Table, case: Case) -> FrequencyDomainSpec:
    """Validate ``[frequency_domain]`` (see the module docstring)."""
    known = [c.name for c in case.configurations]
    names = t.raw("configurations", known)
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise t.error("configurations", "must list configuration names", names)
    for n in names:
        if n not in known:
            raise t.error("configurations", f"names no configuration; known: {known}", n)
    if len(set(names)) != len(names):
        raise t.error("configurations", "names a configuration twice", names)
    ordered = [known[0]] + [n for n in names if n != known[0]]
    hulls = [h for m in case.configurations[0].members for h in _hulls_of(case, m)]
    all_hulls = [b.name for b in case.bodies]
    plot = t.raw("plot_hulls", hulls[:1])
    if not isinstance(plot, list) or not all(isinstance(n, str) for n in plot):
        raise t.error("plot_hulls", "must list hull names", plot)
    for n in plot:
        if n not in all_hulls:
            raise t.error("plot_hulls", f"names no hull; hulls are {all_hulls}", n)
    gap = None
    g = t.table("gap_resonance", None)
    if g is not None:
        body = g.str("body", hulls[0])
        if body not in all_hulls:
            raise g.error("body", f"names no hull; hulls are {all_hulls}", body)
        gap = GapResonanceSpec(body=body, modes=g.int("modes", 7, min=1, max=50))
        g.finish()
    spec = FrequencyDomainSpec(configurations=tuple(ordered), figures=t.bool("figures", True),
                               plot_hulls=tuple(plot), gap_resonance=gap,
                               line_dynamics=t.bool("line_dynamics", True),
                               line_amplitude=t.float("line_amplitude", 0.1, positive=True, max=10.0))
    t.finish()
    return spec

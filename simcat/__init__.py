"""simcat: dynamics of floating bodies close together, tied by flexible connectors.

The pipeline, one subpackage a stage::

    case.toml -> hydro (BEM on Capytaine) -> HydroDB --+--> freqdomain (RAOs, connector forces)
    connectors (beam FEM, static condensation) --------+--> radiation (K(t), A_inf, state space)
    waves (spectra, realisations) --------------------------> timedomain (Cummins equation)
                                                             post (statistics, checks, plots)

Each stage is a library of typed objects; the application layer, :mod:`simcat.app`, reads the
case, wires the stages, keeps the results file and holds the command line. Dependencies run one
way: conventions <- hydro <- connectors <- {freqdomain, radiation} <- timedomain <- post <- app;
waves depends on conventions only (tests/test_architecture.py). Nothing happens at import.
"""

__version__ = "0.1.0"

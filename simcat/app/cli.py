"""The ``simcat`` command. The CLI owns the terminal; the library only logs.

Every case-driven command loads the case, takes the results file's lock for the whole command
and prepares the file (:func:`simcat.app.results.file.session`: an unreadable file is moved aside
before any work, leftover temporaries removed), then asks a
:class:`~simcat.app.pipeline.Pipeline` for what it prints. ``simcat run CASE`` runs, in
pipeline order, every stage the case asks for; each artefact is computed at most once and
reused from the results file when its inputs are unchanged.

The stages (and numpy's heavier companions: scipy.stats and scipy.signal, capytaine,
matplotlib, dask, xarray) are imported by the commands that use them, never at the import of
this module: ``simcat --help`` and ``simcat info`` load none of them
(tests/test_cli_imports.py).
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import __version__
from ..errors import SimcatError

if TYPE_CHECKING:
    from .pipeline import FrequencyDomainRun, Pipeline, SimulationOutcome, SimulationSpec
    from .solvers import Solvers

log = logging.getLogger("simcat")

DESCRIPTION = """\
simcat: dynamics of floating bodies that lie close together and are tied by connectors (twin
barges of a float-over tow, a spar between barges, hinged pontoons). From one case file (TOML)
it solves the hydrodynamics of all bodies together (BEM, Capytaine), condenses the connectors
(beams, hinges, springs), and gives RAOs, connector forces and gap resonances in the frequency
domain, a radiation state space, and time-domain simulations checked against the frequency
domain. Results go to results/<case name>/results.h5; an unchanged input is never recomputed.
"""

EPILOG = """\
Each command runs what it needs before it and reuses what the results file holds.

examples:
  simcat run cases/catamaran_tow.toml
  simcat rao cases/catamaran_tow.toml --no-figures
  simcat info results/catamaran_tow/results.h5 | head

'simcat COMMAND -h' lists a command's options; --quiet and --debug go before or after COMMAND.
"""


class ProgressBar:
    """A one-line progress bar on stderr (the CLI owns the terminal)."""

    def __init__(self, label: str, *, quiet: bool = False) -> None:
        self.label = label
        self.quiet = quiet or not sys.stderr.isatty()
        self.start = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        frac = done / max(total, 1)
        bar = "#" * int(30 * frac)
        spent = time.perf_counter() - self.start
        print(f"\r{self.label}: [{bar:<30}] {100 * frac:5.1f}%  {spent:6.1f} s", end="",
              file=sys.stderr, flush=True)
        if done >= total:
            print(file=sys.stderr)


class _ImportFormats:
    """The formats ``simcat import`` reads (:data:`simcat.io.formats.FORMATS`), as argparse
    ``choices`` read when a command line is checked or ``simcat import -h`` is printed: the
    parser is built (``simcat --help``) without importing numpy."""

    def _names(self) -> tuple[str, ...]:
        from ..io.formats import FORMATS

        return tuple(FORMATS)

    def __iter__(self) -> Any:
        return iter(self._names())

    def __contains__(self, item: object) -> bool:
        return item in self._names()


def add_case_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments every case-driven command takes: CASE and ``--out``."""
    parser.add_argument("case", help="the case file (TOML)")
    parser.add_argument("--out", metavar="DIR", help="output folder (default results/<case name>)")


def _case_command(func: Callable[[Pipeline, argparse.Namespace], int]
                  ) -> Callable[[argparse.Namespace], int]:
    """A command on a case: the case loaded, its results file locked and prepared first."""

    def command(args: argparse.Namespace) -> int:
        from .clusteropts import cluster_solvers
        from .loader import load_case
        from .pipeline import Pipeline
        from .results.file import results_path_for, session

        case = load_case(args.case)
        path = results_path_for(case.name, args.out)
        with session(path), cluster_solvers(args, path) as solvers:
            return func(Pipeline(case, path, progress=not getattr(args, "quiet", False),
                                 force_bem=getattr(args, "force_bem", False),
                                 **({"solvers": solvers} if solvers is not None else {})), args)

    command.__doc__ = func.__doc__
    return command


# -- the stages as commands --------------------------------------------------------------------
def _bem(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat bem``."""
    names = [args.configuration] if args.configuration else [c.name for c in p.case.configurations]
    for name in names:
        db = p.database(name)
        print(f"{name}: {db.n_dof} DOFs, {len(db.omega)} frequencies, {len(db.heading)} headings")
    print(f"results: {p.path}")
    return 0


def _connectors(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat connectors``."""
    conn = p.connectors()
    if conn is None:
        print(f"{p.case.path}: no [[connectors]]")
    else:
        for it in conn.items:
            nodes = ", ".join(f"{n}@{b}" for n, b in zip(it.master_nodes, it.master_bodies, strict=True))
            print(f"{it.name:16s} {it.kind:7s} masters: {nodes}; slaves: {len(it.slave_nodes)}")
    for variant in p.case.stages.variants:
        p.connectors(None, variant)
    print(f"results: {p.path}")
    return 0


def _write_rao_figures(p: Pipeline, run: FrequencyDomainRun, *, enabled: bool) -> list[Path]:
    """The frequency-domain figures and gap-resonance table (drawn, or reused when stored
    under an unchanged key: :func:`simcat.app.freqstage.write_figures`)."""
    spec = p.case.stages.frequency_domain
    if not enabled or (spec is not None and not spec.figures):
        return []
    from .freqstage import write_figures

    return write_figures(p, run, spec, p.path.parent / "figures")


def _print_written(p: Pipeline, written: list[Path]) -> None:
    """The figures' folder, then the gap-resonance table (its path and the B66 table)."""
    figures = [w for w in written if w.suffix == ".png"]
    if figures:
        print(f"figures: {p.path.parent / 'figures'} ({len(figures)} PNG)")
    for w in written:
        if w.name == "gap_resonance.md":
            parts = w.read_text(encoding="utf-8").split("\n## ")
            b66 = next((part for part in parts if part.startswith("Identified from B66")), None)
            if b66 is not None:
                title, _, body = b66.partition("\n")
                print(f"gap resonance, {title[0].lower() + title[1:]}:")
                print(body.strip())
            print(f"gap resonance table: {w}")


def _rao(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat rao``."""
    run = p.raos()
    written = _write_rao_figures(p, run, enabled=not args.no_figures)
    print(f"RAOs: {p.path} ({', '.join(run.raos)}"
          + (f"; variants {', '.join(run.variants)}" if run.variants else "") + ")")
    _print_written(p, written)
    return 0


def _stored_fit_summary(p: Pipeline) -> str:
    import h5py

    with h5py.File(p.path, "r") as f:     # the main configuration's fit is at the root
        return str(f["radiation"].attrs.get("summary", "")) if "radiation" in f else ""


def fit_and_report(p: Pipeline, *, plots: bool) -> str:
    try:
        p.radiation()
    except SimcatError as exc:
        if getattr(exc, "key", "") in ("radiation.accuracy", "radiation.motion_accuracy"):
            print(_stored_fit_summary(p))     # the fit below its target: its table, then the error
        raise
    fresh = p.fresh_fits.get(p.main)
    if fresh is None:
        return "radiation fit reused (inputs unchanged)\n" + _stored_fit_summary(p)
    if plots:
        from ..radiation.inert import radiating_subset
        from ..radiation.plots import plot_radiation

        plot_radiation(fresh, radiating_subset(p.database())[1], p.path.parent / "figures")
    return fresh.report.summary()


def _fit(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat fit``."""
    print(fit_and_report(p, plots=not args.no_figures))
    print(f"results: {p.path}")
    return 0


def _print_statistics(outcome: SimulationOutcome, spec: SimulationSpec) -> None:
    stats = outcome.statistics
    note = " (stored run, inputs unchanged)" if outcome.reused else ""
    print(f"simulation {outcome.name}: {spec.duration:.0f} s, {spec.integrator} path{note}")
    if not stats:
        return
    print(f"  {'quantity':<34} {'std':>11} {'sig. ampl.':>11} {'max':>11} {'MPM':>11}")
    for i, nm in enumerate(stats["names"]):
        print(f"  {nm:<34} {stats['std'][i]:>11.4g} {stats['significant_amplitude'][i]:>11.4g} "
              f"{stats['maximum'][i]:>11.4g} {stats['most_probable_maximum'][i]:>11.4g}")


def _simulate_all(p: Pipeline, *, only: str | None, quiet: bool, force: bool = False) -> list[str]:
    outcomes = p.simulate(only, progress=lambda name: ProgressBar(name, quiet=quiet), force=force)
    specs = {s.name: s for s in p.case.stages.simulations}
    if not quiet:
        for o in outcomes:
            _print_statistics(o, specs[o.name])
    return [o.name for o in outcomes]


def _simulate(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat simulate``."""
    names = _simulate_all(p, only=args.only, quiet=args.quiet, force=args.force)
    if not names:
        print(f"{p.case.path}: no [[simulations]] to run")
    print(f"results: {p.path}")
    return 0


def _check(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat check``."""
    passed, table = p.check(quick=args.quick)
    print(table)
    print(f"results: {p.path} (check/), report: {p.path.parent / 'check.md'}")
    return 0 if passed else 1


def _run(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat run``: every stage the case asks for, in pipeline order."""
    case = p.case
    for config in case.configurations:
        p.database(config.name)
    if case.stages.connectors:
        p.connectors()
        for variant in case.stages.variants:
            p.connectors(None, variant)
    if case.stages.frequency_domain is not None:
        run = p.raos(case.stages.frequency_domain)
        _print_written(p, _write_rao_figures(p, run, enabled=not args.no_figures))
    if case.stages.radiation is not None:
        print(fit_and_report(p, plots=not args.no_figures))
    if case.stages.simulations:
        _simulate_all(p, only=None, quiet=args.quiet)
    print(f"results: {p.path}")
    return 0


def _sweep(p: Pipeline, args: argparse.Namespace) -> int:
    """``simcat sweep``: the case's [[sweeps]] (or one), on Dask or in this process."""
    from ..errors import CaseError
    from .sweep import describe_failures, run_sweep, write_operability_figure

    specs = p.case.stages.sweeps
    if args.only is not None:
        specs = tuple(s for s in specs if s.name == args.only)
        if not specs:
            known = [s.name for s in p.case.stages.sweeps]
            raise CaseError(str(p.case.path), "sweeps", f"has no sweep {args.only!r}; known: {known}")
    if not specs:
        print(f"{p.case.path}: no [[sweeps]] to run")
        return 0
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if (workers > 0 or args.scheduler) and not getattr(args, "debug", False):
        import distributed  # noqa: F401  (its logging set-up runs on import: quieten it after)

        logging.getLogger("distributed").setLevel(logging.WARNING)
    failed = 0
    for spec in specs:
        outcome = run_sweep(p, spec, workers=workers, scheduler=args.scheduler,
                            progress=ProgressBar(f"sweep {spec.name}", quiet=args.quiet))
        print(f"sweep {spec.name}: {outcome.computed} tasks computed, {outcome.reused} reused, "
              f"{len(outcome.failures)} failed ({outcome.wall_time:.1f} s)")
        if outcome.csv_path is not None:
            print(outcome.csv_path.read_text(encoding="utf-8").rstrip())
            print(f"operability table: {outcome.csv_path}")
        if not args.no_figures and outcome.sea_states:
            print(f"figure: {write_operability_figure(p, spec, outcome)}")
        for line, failure in zip(describe_failures(outcome.failures), outcome.failures, strict=True):
            print(f"  failed: {line}")
            if getattr(args, "debug", False) and failure.traceback:
                print(failure.traceback, file=sys.stderr)
        failed += len(outcome.failures)
    print(f"results: {p.path} (sweeps/)")
    if failed:
        print(f"simcat: {failed} task(s) failed; a rerun computes them (and only them) again",
              file=sys.stderr)
        return 1
    return 0


# -- files of other codes, and the results file ------------------------------------------------
def _cmd_import(args: argparse.Namespace) -> int:
    from ..hydro.sanity_physics import database_constants_problem
    from ..io.formats import ImportedDB, apply_case, read_imported
    from .loader import load_case
    from .results.file import session, update
    from .results.hydro import write_imported_group

    case = load_case(args.case) if args.case else None
    imported = read_imported(args.file, args.format, rho=args.rho if args.rho else
                             (case.environment.rho if case else None))
    problem = database_constants_problem(imported.db)
    if problem is not None and not (case is not None and case.environment.allow_nonphysical):
        from ..errors import CaseError

        name, value, text = problem
        raise CaseError(str(args.file), name, f"{text}; or give --case with a case whose "
                        "[environment] allow_nonphysical = true", value)
    if case is not None:
        imported = ImportedDB(db=apply_case(imported.db, case), added_mass_zero=imported.added_mass_zero,
                              motion_rao=imported.motion_rao, irf_time=imported.irf_time, irf=imported.irf,
                              source_format=imported.source_format, notes=imported.notes)
    path = Path(args.out) / "results.h5"
    with session(path), update(path, case_text=case.text if case else None) as f:
        write_imported_group(f, imported)
    db = imported.db
    print(f"{args.file}: {len(db.bodies)} bodies, {len(db.omega)} frequencies, {len(db.heading)} headings")
    for note in imported.notes:
        print(f"  note: {note}")
    print(f"results: {path}")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from .export import export
    from .results.file import readable_problem

    problem = readable_problem(args.results) if Path(args.results).exists() else "does not exist"
    if problem is not None:
        raise SimcatError(f"{args.results}: {problem}")
    files, notes = export(args.results, args.format, args.out)
    for note in notes:
        print(f"note: {note}")
    for p in files:
        print(p)
    return 0


def _database_groups(f: Any) -> list[str]:
    """Groups of a results file that hold a database (``<group>/hydro/omega``), root first."""
    import h5py

    found: list[str] = []

    def visit(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Group) and name.rpartition("/")[2] == "hydro" and "omega" in obj:
            found.append(name.rpartition("/")[0] or "/")

    if "hydro" in f and "omega" in f["hydro"]:
        found.append("/")
    f.visititems(visit)
    return list(dict.fromkeys(found))


def _key_values(f: Any) -> list[str]:
    """Lines of the key values of each database of a results file: frequencies, headings,
    environment, body masses and the radiation fit's states."""
    import numpy as np

    from .results.rao import bem_error_lines, variant_error_lines

    lines = []
    for group in _database_groups(f):
        g = f[group]
        hydro = g["hydro"]
        omega = np.asarray(hydro["omega"][()], dtype=float)
        heading = np.asarray(hydro["heading"][()], dtype=float) if "heading" in hydro else np.zeros(0)
        depth = float(hydro.attrs.get("water_depth", np.inf))
        label = "main configuration (/)" if group == "/" else group
        band = (f"{len(omega)} frequencies {omega.min():.4g}-{omega.max():.4g} rad/s" if omega.size
                else "no frequencies")
        heads = "[" + ", ".join(f"{h:g}" for h in heading) + "] deg"
        lines.append(f"  {label}: {band}, headings {heads}")
        lines.append(f"    water depth {'infinite' if not np.isfinite(depth) else f'{depth:g} m'}, "
                     f"rho {float(hydro.attrs.get('rho', np.nan)):g} kg/m^3, "
                     f"g {float(hydro.attrs.get('g', np.nan)):g} m/s^2")
        if "bodies" in g:
            masses = [f"{name} {float(b['mass'][()]):.4g} kg" for name, b in g["bodies"].items()
                      if "mass" in b]
            if masses:
                lines.append("    masses: " + ", ".join(masses))
        if "radiation" in g and "A" in g["radiation"]:
            lines.append(f"    radiation fit: {g['radiation']['A'].shape[0]} states")
        elif group == "/":
            lines.append("    radiation fit: none")
        lines += bem_error_lines(g)   # [mesh] error_estimate: the BEM's largest relative errors
    return lines + variant_error_lines(f)


def _cmd_info(args: argparse.Namespace) -> int:
    import h5py

    from .results.file import readable_problem

    path = Path(args.file)
    if not path.is_file():
        raise SimcatError(f"{path}: no such file")
    problem = readable_problem(path)
    if problem is not None:
        raise SimcatError(f"{path}: {problem}")
    with h5py.File(path, "r") as f:
        print(f"{path}")
        for key in ("simcat_version", "time_convention"):
            if key in f.attrs:
                print(f"  {key}: {f.attrs[key]}")
        values = _key_values(f)
        if values:
            print("key values:")
            for line in values:
                print(line)
        print("contents:")

        def show(name: str, obj: object) -> None:
            depth = name.count("/")
            if isinstance(obj, h5py.Dataset):
                units = obj.attrs.get("units", "")
                units = f" [{units}]" if units else ""
                print(f"  {'  ' * depth}{name.split('/')[-1]}: {obj.dtype} {obj.shape}{units}")
            else:
                print(f"  {'  ' * depth}{name.split('/')[-1]}/")

        f.visititems(show)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand, listed in pipeline order."""
    from .clusteropts import add_bem_cluster_arguments
    from .guards import PANEL_LIMIT

    parser = argparse.ArgumentParser(prog="simcat", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"simcat {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logging")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    # the same two after the command; SUPPRESS keeps a flag given before it
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks and debug logging")
    common.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                        help="no progress bars")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                title="commands, in pipeline order")

    def case_parser(name: str, func: Callable[[Pipeline, argparse.Namespace], int],
                    help: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help, parents=[common])
        add_case_arguments(p)
        p.set_defaults(func=_case_command(func))
        return p

    def no_figures(p: argparse.ArgumentParser, *, alias: bool = False) -> None:
        p.add_argument("--no-figures", dest="no_figures", action="store_true",
                       help="do not write the PNG figures")
        if alias:   # the old spelling of simcat fit, kept working
            p.add_argument("--no-plots", dest="no_figures", action="store_true",
                           help=argparse.SUPPRESS)

    def bem_options(p: argparse.ArgumentParser) -> None:   # --force, --workers, --scheduler
        p.add_argument("--force", dest="force_bem", action="store_true",
                       help=f"solve a BEM above the cost limits (more than {PANEL_LIMIT:,} "
                       "panels, or more memory than the machine has)")
        add_bem_cluster_arguments(p)

    p = case_parser("bem", _bem, "the BEM of the case's configurations (a stored, unchanged "
                    "database is reused)")
    p.add_argument("--configuration", help="only this configuration")
    bem_options(p)
    case_parser("connectors", _connectors, "condense the case's connectors onto its bodies")
    p = case_parser("rao", _rao, "RAOs, connector forces, node motions, figures and gap resonances")
    no_figures(p)
    p = case_parser("fit", _fit, "fit the radiation memory (K(t), A_inf, state space)")
    no_figures(p, alias=True)
    p = case_parser("simulate", _simulate, "run the case's [[simulations]] (time domain)")
    p.add_argument("--only", metavar="NAME", help="run only this simulation")
    p.add_argument("--force", action="store_true", help="run again even when a stored run is current")
    p = case_parser("check", _check, "cross-validate the time and frequency domains (exit 1 "
                    "beyond tolerance)")
    p.add_argument("--quick", action="store_true", help="irregular sea of 1 h instead of 3 h")
    p = case_parser("sweep", _sweep, "run the case's [[sweeps]]: sea states x headings x seeds x "
                    "variants, the operability table")
    p.add_argument("--only", metavar="NAME", help="run only this sweep")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local Dask worker processes (default: the machine's cores; 0: in this "
                   "process, no Dask)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786) instead")
    no_figures(p)
    p = case_parser("run", _run, "every stage the case asks for, in pipeline order")
    no_figures(p)
    bem_options(p)

    p = sub.add_parser("import", parents=[common],
                       help="read another code's hydrodynamic database into a results file")
    p.add_argument("file", help="a database file or run folder")
    p.add_argument("--format", choices=_ImportFormats(), metavar="FORMAT",
                   help="one of %(choices)s (default: guessed from the name)")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder (results.h5 is written there)")
    p.add_argument("--case", help="a case file giving the mass properties, rho and g the format lacks")
    p.add_argument("--rho", type=float, help="water density [kg/m^3] (WAMIT runs without RHO in .frc)")
    p.set_defaults(func=_cmd_import)
    p = sub.add_parser("export", parents=[common],
                       help="write a results file's database (and radiation state space) as WAMIT, "
                       "BEMIO, Capytaine or OpenFAST HydroDyn files")
    p.add_argument("results", help="a results file (.h5)")
    p.add_argument("--format", choices=("wamit", "bemio", "capytaine", "openfast"), required=True,
                   help="openfast: WAMIT files + .ss (needs a radiation fit); bemio: + the state space "
                   "when the file has a fit")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.set_defaults(func=_cmd_export)
    p = sub.add_parser("info", parents=[common],
                       help="what a results file holds: key values and the tree")
    p.add_argument("file", help="a results file (.h5)")
    p.set_defaults(func=_cmd_info)
    p = sub.add_parser("validate", parents=[common], help="rerun the validation cases against "
                       "outside references; report.md, report.json (exit 1 if one fails)")
    p.add_argument("--quick", action="store_true", help="coarse meshes, the quick cases (minutes)")
    p.add_argument("--only", metavar="NAME", action="append", help="run only this case (repeatable)")
    p.add_argument("--out", metavar="DIR", default="results/validate", help="output folder")
    p.set_defaults(func=_cmd_validate)
    return parser


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validate import run_validation

    results = run_validation(Path(args.out), quick=args.quick, only=args.only)
    for r in results:
        print(f"{r.status:>7}  {r.name}  ({r.seconds:.1f} s){'  ' + r.error if r.error else ''}")
    print(f"report: {Path(args.out) / 'report.md'}")
    return 1 if any(r.status == "fail" for r in results) else 0


def main(argv: Sequence[str] | None = None, *, solvers: Solvers | None = None) -> int:
    """Entry point of the ``simcat`` command; returns the exit status.

    ``solvers`` (:class:`simcat.app.solvers.Solvers`) replace the stages' own in the pipeline
    of a case command (scripts and tests; the command line always uses the defaults)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.solvers = solvers
    logging.basicConfig(level=logging.DEBUG if args.debug else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s")
    if not args.debug:
        logging.getLogger("capytaine").setLevel(logging.WARNING)
        logging.getLogger("distributed").setLevel(logging.WARNING)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # output piped into head & co.: stop quietly
        _silence_stdout()
        return 0
    except (SimcatError, ValueError, OSError) as exc:
        if args.debug:
            raise
        print(f"simcat: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("simcat: interrupted", file=sys.stderr)
        return 130


def _silence_stdout() -> None:
    """Point stdout at /dev/null: the reader has gone, and Python's flush at exit would report
    the broken pipe again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):   # stdout without a file descriptor (tests)
        pass


if __name__ == "__main__":
    sys.exit(main())

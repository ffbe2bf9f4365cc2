"""Benchmark: the README's main job on the old code and on this one, in one run.

Runs ``simcat run cases/catamaran_tow.toml --out <tmp>`` twice, each in a fresh output folder
and its own process: first on the base commit (a temporary git worktree of ``--base``, default
the merge base of HEAD and main: the code before the BEM reuse), then on this checkout. Prints
the machine's load before and after, each wall time and peak memory, the ratio of the times,
and from each run's log each configuration's BEM (solved: measured time and memory beside the
estimates, the ratio against the aim of a factor 1.5; solved together with another from its
matrices; or derived from another's solution), the BEM's share of the job and the rest
(connectors, RAOs, figures, the gap table), and the aim of issue 31 (the new job <= 90 s on
two idle cores: only meaningful at a load average below about 0.5). Usage::

    python validation/bem_reuse_benchmark.py [--base COMMIT] [--case cases/catamaran_tow.toml]
    python validation/bem_reuse_benchmark.py --from-text [validation/out/bem_reuse_benchmark.txt]

The printed figures also go to validation/out/bem_reuse_benchmark.json (validation/figures_out.py):
``old`` and ``new``: ``wall`` [s], ``peak_gb``, ``bem``, ``rest`` [s] and per configuration solved
``<name>.{solved, estimated, ratio}`` [s] and ``memory_mb, memory_estimated_mb, memory_ratio``;
``ratio`` (old / new); ``load_before``, ``load_after`` (1-minute load averages). ``--from-text``
writes that file from a stored output without running anything.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import captured, from_text, write_figures  # noqa: E402

_SOLVED = re.compile(r"configuration '(\w+)'.*BEM solved in ([0-9.]+) s; estimated ([0-9.]+) s.*"
                     r"peak memory \+([0-9.]+) MB \(estimated ([0-9.]+) MB: measured/estimated ([0-9.]+)\)")


def figures_from_text(text: str) -> dict:
    """The figures of a printed output of this benchmark (module docstring)."""
    figures: dict = {}
    section: dict = figures
    for line in text.splitlines():
        if m := re.match(r"load (before|after):.*load average: ([0-9.]+)", line):
            figures[f"load_{m.group(1)}"] = float(m.group(2))
        elif m := re.match(r"\s+(old|new) \(.*\):\s+([0-9.]+) s, peak memory ([0-9.]+) GB", line):
            figures.setdefault(m.group(1), {}).update(wall=float(m.group(2)), peak_gb=float(m.group(3)))
        elif m := re.match(r"\s+old / new: ([0-9.]+)x", line):
            figures["ratio"] = float(m.group(1))
        elif m := re.match(r"(old|new):$", line):
            section = figures.setdefault(m.group(1), {})
        elif m := _SOLVED.search(line):
            solved, estimated = float(m.group(2)), float(m.group(3))
            section[m.group(1)] = {"solved": solved, "estimated": estimated, "ratio": solved / estimated,
                                   "memory_mb": float(m.group(4)), "memory_estimated_mb": float(m.group(5)),
                                   "memory_ratio": float(m.group(6))}
        elif m := re.match(r"\s+BEM solves ([0-9.]+) s, the rest of the job ([0-9.]+) s", line):
            section.update(bem=float(m.group(1)), rest=float(m.group(2)))
    return figures


def _load() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def _run(code: Path, case: Path, out: Path) -> tuple[float, float, str]:
    """Wall time [s], peak resident memory [bytes] and log of ``simcat run`` with the simcat of
    ``code`` (its own process, waited for with os.wait4 for its own resource usage)."""
    env = dict(os.environ, PYTHONPATH=str(code))
    out.mkdir(parents=True)
    log_path = out.parent / f"{out.name}.log"
    start = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen([sys.executable, "-m", "simcat", "--quiet", "run", str(case), "--out", str(out)],
                                cwd=code, env=env, stdout=subprocess.DEVNULL, stderr=log)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    text = log_path.read_text()
    if proc.returncode != 0:
        raise SystemExit(f"simcat run failed in {code} (exit {proc.returncode}):\n{text[-3000:]}")
    return wall, usage.ru_maxrss * 1024.0, text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default=None, help="commit of the old code (default: merge-base HEAD main)")
    parser.add_argument("--case", default="cases/catamaran_tow.toml")
    parser.add_argument("--from-text", nargs="?", const="", default=None, metavar="FILE",
                        help="write the JSON from a stored output (default validation/out/bem_reuse_benchmark.txt)")
    args = parser.parse_args()
    if args.from_text is not None:
        print(f"wrote {from_text(__file__, figures_from_text, args.from_text or None)}")
        return
    with captured() as text:
        _benchmark(args)
    print(f"wrote {write_figures(__file__, figures_from_text(text.getvalue()))}")


def _benchmark(args: argparse.Namespace) -> None:
    """Run the two jobs and print what the module docstring says."""
    base = args.base or subprocess.run(["git", "merge-base", "HEAD", "main"], cwd=ROOT, capture_output=True,
                                       text=True, check=True).stdout.strip()
    case = (ROOT / args.case).resolve()
    with tempfile.TemporaryDirectory(prefix="bem_reuse_") as tmp:
        old_code = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(old_code), base], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            print(f"load before: {_load()}")
            old, old_rss, old_log = _run(old_code, case, Path(tmp) / "old")
            new, new_rss, log = _run(ROOT, case, Path(tmp) / "new")
            print(f"load after:  {_load()}")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old_code)], cwd=ROOT, check=False,
                           capture_output=True)
    print(f"simcat run {args.case} (nproc {os.cpu_count()}, OMP_NUM_THREADS "
          f"{os.environ.get('OMP_NUM_THREADS', 'unset')})")
    print(f"  old ({base[:10]}): {old:7.1f} s, peak memory {old_rss / 1e9:.2f} GB")
    print(f"  new (this code): {new:7.1f} s, peak memory {new_rss / 1e9:.2f} GB")
    print(f"  old / new: {old / new:.2f}x")
    for label, text, wall in (("old", old_log, old), ("new", log, new)):
        print(f"{label}:")
        bem = 0.0
        for line in text.splitlines():
            if re.search(r"BEM solved in|derived from configuration|BEM cost rates|solving the BEM problems together",
                         line):
                print("  " + re.sub(r"^.*?(configurations? \[?'|BEM cost)", r"\1", line, count=1))
            m = re.search(r"BEM solved in ([0-9.]+) s; estimated ([0-9.]+) s", line)
            if m:
                seconds, estimate = float(m.group(1)), float(m.group(2))
                bem += seconds
                ratio = seconds / estimate
                print(f"    measured/estimated {ratio:.2f}: "
                      + ("within" if 1 / 1.5 <= ratio <= 1.5 else "outside") + " the factor 1.5")
        print(f"  BEM solves {bem:.1f} s, the rest of the job {wall - bem:.1f} s")
    print(f"aim (issue 31): new job <= 90 s on two idle cores: {new:.1f} s, "
          + ("met" if new <= 90.0 else "not met") + f" at this load ({_load()})")


if __name__ == "__main__":
    main()

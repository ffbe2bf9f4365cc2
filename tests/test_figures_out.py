"""validation/figures_out.py's text helpers and the benchmarks' parsers of their own printed output.

A benchmark that prints text writes its JSON from that text (``captured`` keeps a copy), and
``from_text`` rebuilds the JSON of a stored output: each parser must read back the numbers of
a fabricated output exactly, and a line it does not know must leave no figure.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

VALIDATION = Path(__file__).resolve().parents[1] / "validation"
sys.path.insert(0, str(VALIDATION))

import figures_out  # noqa: E402


def test_captured_prints_and_keeps_a_copy(capsys):
    with figures_out.captured() as text:
        print("line 1.5 s")
    assert text.getvalue() == "line 1.5 s\n"
    assert capsys.readouterr().out == "line 1.5 s\n"


def test_from_text_writes_the_parsed_figures_and_names_the_text(tmp_path, monkeypatch):
    monkeypatch.setattr(figures_out, "OUT", tmp_path)
    (tmp_path / "demo.txt").write_text("wall 12.5 s\n")
    path = figures_out.from_text("validation/demo.py", lambda text: {"wall": float(text.split()[1])})
    record = json.loads(path.read_text())
    assert path == tmp_path / "demo.json"
    assert record["figures"] == {"wall": 12.5}
    assert record["script"] == "validation/demo.py"
    assert "demo.txt" in record["generated"] and "demo.txt" in record["machine"]


def test_bem_reuse_benchmark_reads_its_output():
    from bem_reuse_benchmark import figures_from_text

    old_twin = ("  configuration 'twin': BEM solved in 40.0 s; estimated 80.0 s (calibrated): measured/estimated"
                " 0.50, peak memory +70 MB (estimated 35 MB: measured/estimated 2.00)")
    new_twin = ("  configuration 'twin' (with 'single' from its matrices): BEM solved in 30.0 s; estimated 20.0 s"
                " (calibrated): measured/estimated 1.50, peak memory +10 MB (estimated 40 MB: measured/estimated 0.25)")
    text = f"""load before: 12:00:00 up 1:00,  0 user,  load average: 0.75, 1.00, 1.25
load after:  12:02:00 up 1:02,  0 user,  load average: 1.5, 1.00, 1.25
simcat run cases/catamaran_tow.toml (nproc 2, OMP_NUM_THREADS unset)
  old (abcdef1234):    90.0 s, peak memory 0.30 GB
  new (this code):    60.0 s, peak memory 0.40 GB
  old / new: 1.50x
old:
{old_twin}
  BEM solves 40.0 s, the rest of the job 50.0 s
new:
{new_twin}
  BEM solves 30.0 s, the rest of the job 30.0 s
aim (issue 31): new job <= 90 s on two idle cores: 60.0 s, met
"""
    got = figures_from_text(text)
    assert got["load_before"] == 0.75 and got["load_after"] == 1.5 and got["ratio"] == 1.5
    assert got["old"]["wall"] == 90.0 and got["old"]["peak_gb"] == 0.30
    assert got["old"]["twin"] == {"solved": 40.0, "estimated": 80.0, "ratio": 0.5, "memory_mb": 70.0,
                                  "memory_estimated_mb": 35.0, "memory_ratio": 2.0}
    assert got["new"]["twin"]["ratio"] == pytest.approx(1.5) and got["new"]["twin"]["memory_ratio"] == 0.25
    assert got["new"]["bem"] == 30.0 and got["new"]["rest"] == 30.0 and "single" not in got["new"]


def test_qtf_cost_reads_its_output():
    from qtf_cost import figures_from_text

    text = """1. cost (median of repeats)
   newman                         0.050 s   1.0
   qtf, strip 0.05 rad/s          0.500 s   10.0   (80 diagonals)
   qtf, whole square (1.40)      20.000 s  400.0   (2000 diagonals)

2. Newman-shaped QTF, whole square, against newman: max |difference| / max |F| = 2.5e-15

3. std of the slow surge force by strip, relative to the whole square's (complex QTF)
   strip 0.05 rad/s:  0.125
   newman (real, no phase):   0.875
"""
    got = figures_from_text(text)
    assert got["cost"] == {"newman": {"seconds": 0.05, "ratio": 1.0},
                           "strip_0_05": {"seconds": 0.5, "ratio": 10.0, "diagonals": 80},
                           "whole": {"seconds": 20.0, "ratio": 400.0, "diagonals": 2000}}
    assert got["newman_shaped_error"] == 2.5e-15
    assert got["std_ratio"] == {"strip_0_05": 0.125, "newman": 0.875}


def test_sweep_benchmark_reads_its_output():
    pytest.importorskip("dask")
    from sweep_benchmark import figures_from_text

    text = """model: x on 6 m panels, 27 frequencies; 400 states in all (10.0 s to build or read)
model build (discretisation of 400 states, once a run): 0.25 s
run                                 wall [s]  vs loop  CPU/task [s]  vs loop  task thread  load
in-process loop                         8.00     1.00         0.500     1.00        0.500 1.1 -> 1.1
2 workers, 1 task a submit              4.00     2.00         0.520     1.04        0.510 1.1 -> 1.1
2 plain processes (no Dask)             5.00     1.60         0.600     1.20        0.590 1.3 -> 1.3
Dask's cost per task (2 workers x the run's wall - the tasks' wall on the workers) / tasks: 12 ms (a task)
"""
    got = figures_from_text(text)
    assert got["model"] == {"states": 400, "build": 0.25}
    assert got["scaling"]["workers_1"] == {"wall": 4.0, "speedup": 2.0, "cpu_task": 0.52, "cpu_ratio": 1.04,
                                           "task_thread": 0.51}
    assert got["scaling"]["processes"]["speedup"] == 1.6 and got["scaling"]["loop"]["wall"] == 8.0
    assert got["scaling"]["dask_cost_ms"] == 12.0 and "workers_4" not in got["scaling"]

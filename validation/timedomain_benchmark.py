"""Speed of the time domain: a 3-hour irregular sea on the twin barges with beams, dt = 0.1 s.

One table: the linear fast path (excitation synthesis included), the general path with two
fenders (the events path, :mod:`simcat.timedomain.events`: blocks of exact steps where no element
is near, exact piecewise steps with located events where one is), a direct-convolution baseline (Newmark
average acceleration with the memory integral summed over the retardation function K(t) at
every step, the way a code without a state-space model integrates the Cummins equation), and
the FFT synthesis of the frequency-domain realisation (``simcat check`` (c)), in one run. Each
line also says how far its record is from the fast path's.

    python validation/timedomain_benchmark.py [--coarse] [--out DIR]

``--coarse`` uses a 6 m mesh and 12 BEM frequencies (a quick run); without it the case as
shipped (``cases/twin_barges_beams_timedomain.toml``; the BEM database is reused from the
results file when it is there).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.app.loader import case_from_dict  # noqa: E402
from simcat.app.pipeline import Pipeline  # noqa: E402
from simcat.case import resolve_extends, with_overrides  # noqa: E402
from simcat.post.check import significant  # noqa: E402
from simcat.timedomain.case import SeaSpec  # noqa: E402
from simcat.timedomain.excitation import excitation_force  # noqa: E402
from simcat.timedomain.integrate import BLOCK, discretise, simulate_general, simulate_linear  # noqa: E402
from simcat.timedomain.nonlinear import ElementSpec, build_elements  # noqa: E402

DURATION, DT = 10800.0, 0.1
COARSE = {"mesh.panel_size": 6.0, "hydrodynamics.omega": {"start": 0.2, "stop": 1.3, "num": 12},
          "hydrodynamics.refine": []}


KERNEL_LENGTH = 60.0
"""Memory of the convolution baseline [s]. It is not where K(t) has died out: on the shipped
case the barges' fitted K(t) is still 3.7e-2 of its peak at 60 s (the script prints the ratio),
so the baseline also carries a truncation of the memory. A kernel long enough to decay below
1 % would make the baseline slower still (its cost per step grows with the number of lags):
the speed ratio it is quoted with is a lower bound."""


def fitted_kernel(model, dt, length):
    """K(t) = C_r exp(A_r t) B_r at t = 0, dt, ..., length: the fast path's own kernel, so that
    the baseline integrates the same model and differs only by its method."""
    lam, vec = np.linalg.eig(model.radiation_a)
    left = model.radiation_c @ vec                        # (n, nr)
    right = np.linalg.solve(vec, model.radiation_b)       # (nr, n)
    tk = np.arange(0.0, length + dt / 2, dt)
    return np.einsum("ir,tr,rj->tij", left, np.exp(np.outer(tk, lam)), right).real


def convolution_baseline(model, t, force):
    """Newmark (gamma 1/2, beta 1/4) with mu_k = dt sum_j w_j K_j v_{k-j} (trapezoid)."""
    n = model.n_dof
    dt = t[1] - t[0]
    k_r = fitted_kernel(model, dt, KERNEL_LENGTH)
    nk = len(k_r)
    k_hist = np.transpose(k_r[1:], (1, 0, 2)).reshape(n, (nk - 1) * n)   # [a, (j, b)]
    m, c, k = model.mass, model.damping + 0.5 * dt * k_r[0], model.stiffness
    s_inv = np.linalg.inv(m + 0.5 * dt * c + 0.25 * dt**2 * k)
    nt = len(t)
    x = np.zeros((nt, n))
    v_pad = np.zeros((nk + nt, n))           # v_pad[nk + i] = v_i
    a = np.linalg.solve(m, force[0])
    for i in range(nt - 1):
        hist = dt * (k_hist @ v_pad[i + 2:nk + i + 1][::-1].ravel())
        v_i = v_pad[nk + i]
        rhs = force[i + 1] - hist - c @ (v_i + 0.5 * dt * a) - k @ (x[i] + dt * v_i + 0.25 * dt**2 * a)
        a_new = s_inv @ rhs
        v_pad[nk + i + 1] = v_i + 0.5 * dt * (a + a_new)
        x[i + 1] = x[i] + dt * v_i + 0.25 * dt**2 * (a + a_new)
        a = a_new
    return x, v_pad[nk:], nk


def gap_fenders(system):
    """Two fenders in the gap with 5 m clearance: checked at every step, they never close, so
    the general path's answer can be compared with the fast path's."""
    specs = tuple(ElementSpec(name=f"fender{i}", kind="contact", body="barge1",
                              point=np.array([x, -20.5, 0.0]), body_b="barge2",
                              point_b=np.array([x, 20.5, 0.0]), axis=np.array([0.0, 1.0, 0.0]),
                              offset=5.0, stiffness=1e7, damping=1e5)
                  for i, x in enumerate((-30.0, 30.0)))
    return build_elements(specs, system.db)


def timed(fn, *args, **kwargs):
    """(fn's result, wall [s], CPU of this process [s])."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0, time.process_time() - c0


def nrms(a, b, keep):
    return float(np.max(np.sqrt(np.mean((a[:, keep] - b[:, keep]) ** 2, axis=0)
                                / np.mean(b[:, keep] ** 2, axis=0))))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--coarse", action="store_true", help="6 m mesh, 12 BEM frequencies")
    p.add_argument("--out", default=None, help="results folder (BEM database cache)")
    p.add_argument("--duration", type=float, default=DURATION,
                   help=f"record length [s] (default {DURATION:.0f}: 3 h); a shorter one on a "
                        "loaded machine keeps the ratios")
    args = p.parse_args(argv)
    duration = args.duration
    path = ROOT / "cases" / "twin_barges_beams_timedomain.toml"
    raw = resolve_extends(tomllib.loads(path.read_text()), path.parent, file=str(path))
    if args.coarse:
        raw = with_overrides(raw, COARSE)
    case = case_from_dict(raw, path=path)
    out = Path(args.out) if args.out else ROOT / "results" / (case.name + ("_coarse" if args.coarse else ""))
    t0 = time.perf_counter()
    system = Pipeline(case, out / "results.h5").system()
    t_build = time.perf_counter() - t0
    model = system.model
    sea = SeaSpec(kind="jonswap", heading=np.pi / 2, hs=2.0, tp=9.0, gamma=3.3, seed=1)
    t = np.arange(0.0, duration, DT)

    t0 = time.perf_counter()
    disc = discretise(model, DT)
    t_disc = time.perf_counter() - t0

    fast_times, fast_cpu = [], []
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        waves = sea.components(duration=duration, dt=DT)
        force = excitation_force(system.db, waves, t, ramp_duration=200.0)
        fast = simulate_linear(model, t, force, discretisation=disc)
        fast_times.append(time.perf_counter() - t0)
        fast_cpu.append(time.process_time() - c0)
    t_fast, c_fast = float(np.median(fast_times)), float(np.median(fast_cpu))
    (_, t_exc, c_exc) = timed(excitation_force, system.db, waves, t, ramp_duration=200.0)

    fenders = gap_fenders(system)

    def general_path():
        disc_g = discretise(model, DT)          # its discretisation counted
        return simulate_general(model, t, force, nonlinear_force=fenders, discretisation=disc_g)

    general, t_general, c_general = timed(general_path)
    (x_conv, _, nk), t_conv, c_conv = timed(convolution_baseline, model, t, force)
    fd, t_fft, c_fft = timed(system.synthesise, waves, t)

    tail = t >= 600.0
    keep = significant(model.dof_names, fast.motion[tail].std(axis=0), 0.02)
    d_general = float(np.max(np.abs(general.motion - fast.motion)[:, keep])
                      / np.max(np.abs(fast.motion[:, keep])))
    d_conv = nrms(x_conv[tail], fast.motion[tail], keep)
    d_fd = nrms(fd["motion"][tail], fast.motion[tail], keep)

    print(f"twin barges with beams ({'coarse' if args.coarse else 'as shipped'}): "
          f"{model.n_dof} DOFs, {model.n_radiation_states} radiation states, "
          f"{model.n_states} states; {duration / 3600:.2g} h JONSWAP Hs 2 m Tp 9 s beam sea, dt = {DT} s, "
          f"{len(t)} steps, {len(waves.omega)} wave components")
    k_r = fitted_kernel(model, DT, KERNEL_LENGTH)
    decay = np.abs(k_r[-1]).max() / np.abs(k_r).max()
    print(f"model built in {t_build:.1f} s (BEM/fit), discretised once in {t_disc * 1e3:.0f} ms; "
          f"|K({KERNEL_LENGTH:.0f} s)| / max |K| = {decay:.1e}")
    head = (f"{'method':<46} {'wall [s]':>9} {'CPU [s]':>8} {'x real time':>12} {'vs fast':>9}"
            "  difference from the fast path")
    print(head)
    print("-" * len(head))
    rows = [
        ("fast path (synthesis + exact LTI, blocks)", t_fast, c_fast, "reference"),
        ("  of which excitation synthesis (FFT)", t_exc, c_exc, ""),
        ("general path (events, 2 fenders)", t_general, c_general,
         f"max |dx| / max |x| = {d_general:.1e}"),
        (f"direct convolution (Newmark, K(t) {nk} lags)", t_conv, c_conv,
         f"NRMS = {d_conv:.1e} (same model; Newmark's 2nd order)"),
        ("FFT synthesis of FD realisation (check (c))", t_fft, c_fft,
         f"NRMS = {d_fd:.1e} (BEM vs fitted radiation)"),
    ]
    for name, wall, cpu, note in rows:
        print(f"{name:<46} {wall:>9.3f} {cpu:>8.3f} {duration / wall:>12,.0f} {wall / t_fast:>9.1f}"
              f"  {note}")
    print(f"fast path vs convolution: {t_conv / t_fast:,.0f}x faster (CPU {c_conv / c_fast:,.0f}x); "
          f"general path vs convolution: {t_conv / t_general:,.1f}x faster "
          f"(CPU {c_conv / c_general:,.1f}x); load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores (wall times stretch under load, CPU times much less)")
    # multiply-adds per step, what bounds the ratio: the convolution's memory sum n^2 N_k against
    # the fast path's block products (free response N p, forced response L n p / 2 on average,
    # block drive N n (L + 1) / L, block step N^2 / L; p = 3n outputs)
    n, n_s, big_l = model.n_dof, model.n_states, BLOCK
    work_conv = n * n * (nk - 1)
    work_fast = n_s * 3 * n + big_l * n * 3 * n / 2 + n_s * n * (big_l + 1) / big_l + n_s**2 / big_l
    print(f"multiply-adds per step: convolution n^2 N_k = {work_conv:,.0f}; fast path "
          f"{work_fast:,.0f} ({n_s} states, blocks of {big_l}); ratio {work_conv / work_fast:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

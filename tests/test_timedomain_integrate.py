"""The integrators of the Cummins model against closed forms and each other."""

from __future__ import annotations

import numpy as np
import pytest

import simcat.timedomain.integrate as integrate_module
from simcat.timedomain import CumminsModel, discretise, simulate_general, simulate_linear

# one DOF: m x'' + b x' + int K(t - tau) x'(tau) d tau + k x = f, K(t) = c exp(-a t)
M, B, K, C_KERNEL, A_KERNEL = 2.0, 0.1, 3.0, 0.4, 0.5


def one_dof(stiffness: float = K) -> CumminsModel:
    return CumminsModel(dof_names=("x",), mass=np.array([[M]]), damping=np.array([[B]]),
                        stiffness=np.array([[stiffness]]), radiation_a=np.array([[-A_KERNEL]]),
                        radiation_b=np.array([[1.0]]), radiation_c=np.array([[C_KERNEL]]))


def closed_form_free_decay(t: np.ndarray, x0: float, v0: float) -> tuple[np.ndarray, np.ndarray]:
    """Laplace: [(m s^2 + b s + k)(s + a) + c s] X = (m s x0 + m v0 + b x0)(s + a) + c x0,
    inverted by the residues at the three roots of the cubic."""
    a, c = A_KERNEL, C_KERNEL
    den = np.polyadd(np.polymul([M, B, K], [1, a]), [c, 0])
    num = np.polyadd(np.polymul([M * x0, M * v0 + B * x0], [1, a]), [c * x0])
    roots = np.roots(den)
    dden = np.polyder(den)
    res = [np.polyval(num, r) / np.polyval(dden, r) for r in roots]
    x = sum(c * np.exp(r * t) for c, r in zip(res, roots, strict=True))
    v = sum(c * r * np.exp(r * t) for c, r in zip(res, roots, strict=True))
    return x.real, v.real


def kernel_transfer_closed_form(omega: float) -> complex:
    """X/F for f = Re{F e^{-i w t}}: K_hat = c / (a - i w)."""
    return 1.0 / (-M * omega**2 - 1j * omega * (B + C_KERNEL / (A_KERNEL - 1j * omega)) + K)


@pytest.mark.parametrize("path", ["linear", "general"])
def test_one_dof_memory_kernel_free_decay_matches_closed_form(path: str) -> None:
    t = np.arange(0.0, 60.0, 0.05)
    sim = simulate_linear if path == "linear" else simulate_general
    r = sim(one_dof(), t, motion0=np.array([0.3]), velocity0=np.array([-0.1]))
    exact, exact_v = closed_form_free_decay(t, 0.3, -0.1)
    # both paths are exact for an unforced linear model: rounding only
    np.testing.assert_allclose(r.motion[:, 0], exact, atol=1e-11 * 0.3)
    np.testing.assert_allclose(r.velocity[:, 0], exact_v, atol=1e-11 * 0.3)
    kernel = one_dof().memory_kernel(np.array([0.0, 2.0]))[:, 0, 0]
    np.testing.assert_allclose(kernel, C_KERNEL * np.exp(-A_KERNEL * np.array([0.0, 2.0])))


def test_one_dof_steady_state_matches_closed_form_transfer() -> None:
    w, dt = 1.3, 0.05
    t = np.arange(0.0, 300.0, dt)
    f = np.cos(w * t)[:, None]
    r = simulate_linear(one_dof(), t, f)
    h = kernel_transfer_closed_form(w)
    tail = t > 200     # transients decay as exp(-0.07 t): below 1e-6 after 200 s
    # first-order hold of a sinusoid: amplitude sinc^2(w dt / 2) = 1 - 1.4e-3, no phase error
    expected = (h * np.exp(-1j * w * t)).real * np.sinc(w * dt / 2 / np.pi) ** 2
    np.testing.assert_allclose(r.motion[tail, 0], expected[tail], atol=5e-5 * abs(h))
    assert one_dof().transfer(np.array([w]))[0, 0, 0] == pytest.approx(h, rel=1e-12)


def coupled_model() -> CumminsModel:
    """Two coupled DOFs with a passive 4-state radiation block (A = -SPD, C = B^T, so
    S = z.z/2 is a storage function: dS/dt = z.A z + mu.v <= mu.v)."""
    rng = np.random.default_rng(4)
    q = rng.normal(size=(4, 4))
    a = -(q @ q.T + 0.5 * np.eye(4))
    b = rng.normal(size=(4, 2))
    return CumminsModel(dof_names=("p", "q"), mass=np.array([[3.0, 0.4], [0.4, 2.0]]),
                        damping=np.array([[0.02, 0.0], [0.0, 0.01]]),
                        stiffness=np.array([[4.0, -1.0], [-1.0, 2.5]]),
                        radiation_a=a, radiation_b=b, radiation_c=b.T)


def test_free_decay_of_coupled_system_loses_energy_monotonically() -> None:
    m = coupled_model()
    t = np.arange(0.0, 80.0, 0.1)
    x0, v0 = np.array([0.5, -0.2]), np.array([0.0, 0.3])
    for sim in (simulate_linear, simulate_general):
        r = sim(m, t, motion0=x0, velocity0=v0, keep_radiation_state=True)
        z = r.radiation_state
        energy = (0.5 * np.einsum("ti,ij,tj->t", r.velocity, m.mass, r.velocity)
                  + 0.5 * np.einsum("ti,ij,tj->t", r.motion, m.stiffness, r.motion)
                  + 0.5 * np.einsum("ti,ti->t", z, z))
        assert np.all(np.diff(energy) <= 1e-12 * energy[0])   # never gains, to rounding
        assert energy[-1] < 0.05 * energy[0]                  # and does decay


def test_both_paths_agree_on_a_forced_linear_case() -> None:
    m = coupled_model()
    t = np.arange(0.0, 100.0, 0.1)
    rng = np.random.default_rng(1)
    f = np.stack([np.sin(0.9 * t) + 0.3 * np.cos(2.1 * t + 1), np.cos(1.4 * t)], axis=1)
    f = f * (1 + 0.1 * rng.normal(size=f.shape))
    a = simulate_linear(m, t, f)
    b = simulate_general(m, t, f)
    scale = np.abs(a.motion).max()
    np.testing.assert_allclose(b.motion, a.motion, rtol=1e-6, atol=1e-9 * scale)
    np.testing.assert_allclose(b.acceleration, a.acceleration, rtol=1e-6,
                               atol=1e-9 * np.abs(a.acceleration).max())


@pytest.mark.parametrize("block", [1, 7, 32, 600])
def test_block_recursion_equals_step_by_step_recursion(block: int) -> None:
    """The fast path's blocks (any length, a last block cut short, one block longer than the
    record) give the plain recursion y_{k+1} = Phi y_k + Gamma_0 u_k + Gamma_1 u_{k+1}."""
    m = coupled_model()
    t = np.arange(0.0, 50.05, 0.1)                 # 501 steps: not a multiple of 7 or 32
    f = np.stack([np.sin(0.7 * t), np.cos(1.9 * t) * np.exp(-0.01 * t)], axis=1)
    d = discretise(m, 0.1)
    y0 = np.zeros(m.n_states)
    y0[0], y0[3] = 0.1, -0.2
    states = integrate_module._matrix_recursion(d, f, y0)
    output = integrate_module._output_matrix(m)
    out, y_end = integrate_module._block_recursion(d, f, y0, output, block=block)
    reference = states @ output.T
    np.testing.assert_allclose(out, reference, rtol=1e-10, atol=1e-12 * np.abs(reference).max())
    np.testing.assert_allclose(y_end, states[-1], rtol=1e-10, atol=1e-12 * np.abs(states).max())


def _cubic_spring_error(dt: float, reference: np.ndarray, t_end: float) -> float:
    m = one_dof(stiffness=1.0)

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return -2.0 * x - 5.0 * x**3 - 0.3 * v**3

    t = np.arange(0.0, t_end + dt / 2, dt)
    r = simulate_general(m, t, nonlinear_force=force, motion0=np.array([0.4]))
    return float(abs(r.motion[-1, 0] - reference))


def test_general_path_converges_at_fourth_order() -> None:
    t_end = 20.0
    m = one_dof(stiffness=1.0)
    fine_dt = 0.1 / 64
    t = np.arange(0.0, t_end + fine_dt / 2, fine_dt)

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return -2.0 * x - 5.0 * x**3 - 0.3 * v**3

    reference = simulate_general(m, t, nonlinear_force=force, motion0=np.array([0.4])).motion[-1, 0]
    errors = [_cubic_spring_error(dt, reference, t_end) for dt in (0.1, 0.05, 0.025)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # ETDRK4 is fourth order for a smooth force; 3.5 leaves room for the pre-asymptotic range
    assert np.all(orders > 3.5), (errors, orders)


def test_element_with_its_own_state() -> None:
    """A force with a state: a first-order (Maxwell) damper s' = -s/tau + v, F = -c s / tau.

    Its exact twin is a linear radiation state of the model itself, so the general path with
    the element must give the linear model with that state to fourth order."""
    tau, c = 0.8, 0.6
    base = one_dof()

    class Maxwell:
        n_states = 1
        initial_state = np.zeros(1)

        def __call__(self, t, x, v, s):
            return -c * s / tau, -s / tau + v

    twin = CumminsModel(dof_names=("x",), mass=base.mass, damping=base.damping,
                        stiffness=base.stiffness,
                        radiation_a=np.diag([-A_KERNEL, -1 / tau]),
                        radiation_b=np.array([[1.0], [1.0]]),
                        radiation_c=np.array([[C_KERNEL, c / tau]]))
    t = np.arange(0.0, 40.0, 0.05)
    f = np.sin(1.1 * t)[:, None]
    a = simulate_general(base, t, f, nonlinear_force=Maxwell(), motion0=np.array([0.2]))
    b = simulate_linear(twin, t, f, motion0=np.array([0.2]))
    # RK4 on the element state at w dt ~ 0.06: errors ~1e-7 of the motion
    np.testing.assert_allclose(a.motion, b.motion, atol=1e-6 * np.abs(b.motion).max())


def test_discretisation_is_checked_against_the_step() -> None:
    d = discretise(one_dof(), 0.1)
    with pytest.raises(ValueError, match="dt = 0.1"):
        simulate_linear(one_dof(), np.arange(0, 1, 0.2), discretisation=d)
    with pytest.raises(ValueError, match="uniformly"):
        simulate_linear(one_dof(), np.array([0.0, 0.1, 0.3]))

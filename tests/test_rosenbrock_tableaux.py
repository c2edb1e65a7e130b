"""The Rosenbrock tableaux of benchmarks/rub_step_diagnosis.py (ROS34PW2, as solve/rosw.py
has it, and RODAS4), whose step counts docs/solver.md §3 and docs/coastdown.md quote: each
has its order with the exact Jacobian, ROS34PW2 also with another W (a W-method), and RODAS4
not (a Rosenbrock method)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "rub_step_diagnosis.py"
spec = importlib.util.spec_from_file_location("rub_step_diagnosis", SCRIPT)
diagnosis = importlib.util.module_from_spec(spec)
spec.loader.exec_module(diagnosis)


def f(t, y):
    """An autonomous nonlinear oscillator with damping (Duffing)."""
    return np.array([y[1], -y[0] - 0.3 * y[1] - 2.0 * y[0] ** 3])


def jacobian(y):
    return np.array([[0.0, 1.0], [-1.0 - 6.0 * y[0] ** 2, -0.3]])


Y0 = np.array([0.8, -0.4])
STEPS = 0.04 * 0.5 ** np.arange(4)


def _slopes(method, jac):
    """Local orders log2(e(h)/e(h/2)) of the step's error and of its error estimate."""
    errors, estimates = [], []
    for h in STEPS:
        exact = solve_ivp(f, (0.0, h), Y0, method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]
        y_new, est = diagnosis.rosenbrock_step(f, 0.0, Y0, f(0.0, Y0), h, jac, method)
        errors.append(np.linalg.norm(y_new - exact))
        estimates.append(np.linalg.norm(est))
    return np.log2(np.divide(errors[:-1], errors[1:])), np.log2(
        np.divide(estimates[:-1], estimates[1:])
    )


@pytest.mark.parametrize(("method", "order", "estimate"), [("ROS34PW2", 3, 2), ("RODAS4", 4, 3)])
def test_each_tableau_has_its_order_with_the_exact_jacobian(method, order, estimate):
    error_slopes, estimate_slopes = _slopes(method, jacobian(Y0))
    assert error_slopes[-1] == pytest.approx(order + 1, abs=0.3)
    assert estimate_slopes[-1] == pytest.approx(estimate + 1, abs=0.3)


def test_ros34pw2_keeps_its_order_with_any_w_and_rodas4_does_not():
    w_slopes, _ = _slopes("ROS34PW2", np.zeros((2, 2)))
    r_slopes, _ = _slopes("RODAS4", np.zeros((2, 2)))
    assert w_slopes[-1] == pytest.approx(4, abs=0.3)
    assert r_slopes[-1] < 3.5

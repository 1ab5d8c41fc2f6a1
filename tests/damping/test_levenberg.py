"""The damping package's Levenberg–Marquardt against scipy's (MINPACK ``lmder``)."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.damping.levenberg import levenberg_marquardt
from scipy.optimize import least_squares
from tolerances import LM_VS_SCIPY_REL

T_BOX = 0.1 * np.arange(1, 11)  #: abscissae of MINPACK's Box 3-D test function
T_DECAY = np.linspace(0.0, 4.0, 60)  #: times of the decay problems [s]
RNG = np.random.default_rng(3)
Y_DECAY = 2.0 * np.exp(-0.8 * T_DECAY) + 0.3 + 0.01 * RNG.standard_normal(60)
Y_RING = (np.exp(-0.5 * T_DECAY) * np.sin(7.0 * T_DECAY + 0.4)
          + 0.02 * RNG.standard_normal(60))


def _rosenbrock(x):
    return np.array([10.0 * (x[1] - x[0] ** 2), 1.0 - x[0]])


def _rosenbrock_jac(x):
    return np.array([[-20.0 * x[0], 10.0], [-1.0, 0.0]])


def _box(x):
    t = T_BOX
    return np.exp(-t * x[0]) - np.exp(-t * x[1]) - x[2] * (np.exp(-t) - np.exp(-10 * t))


def _box_jac(x):
    t = T_BOX
    return np.column_stack([-t * np.exp(-t * x[0]), t * np.exp(-t * x[1]),
                            -(np.exp(-t) - np.exp(-10 * t))])


def _decay(x):
    return x[0] * np.exp(-x[1] * T_DECAY) + x[2] - Y_DECAY


def _decay_jac(x):
    e = np.exp(-x[1] * T_DECAY)
    return np.column_stack([e, -x[0] * T_DECAY * e, np.ones_like(e)])


def _ring(x):
    a, s, w, p = x
    return a * np.exp(-s * T_DECAY) * np.sin(w * T_DECAY + p) - Y_RING


def _ring_jac(x):
    a, s, w, p = x
    e, ph = np.exp(-s * T_DECAY), w * T_DECAY + p
    return np.column_stack([e * np.sin(ph), -a * T_DECAY * e * np.sin(ph),
                            a * T_DECAY * e * np.cos(ph), a * e * np.cos(ph)])


PROBLEMS = {  #: name: (residual, Jacobian, start)
    "rosenbrock": (_rosenbrock, _rosenbrock_jac, [-1.2, 1.0]),
    "box3d": (_box, _box_jac, [0.0, 10.0, 20.0]),
    "decay": (_decay, _decay_jac, [1.0, 2.0, 0.0]),
    "ring": (_ring, _ring_jac, [1.5, 0.2, 6.5, 0.0]),
}


@pytest.mark.parametrize("name", PROBLEMS)
@pytest.mark.parametrize(("xtol", "ftol", "max_nfev"), [(1e-8, 1e-8, None), (1e-10, 1e-12, 200),
                                                        (1e-8, 1e-8, 4)])
@pytest.mark.parametrize("scaled", [False, True])
def test_levenberg_marquardt_is_scipys_lm(name, xtol, ftol, max_nfev, scaled):
    fun, jac, x0 = PROBLEMS[name]
    x0 = np.array(x0)
    x_scale = np.abs(x0) + 1.0 if scaled else np.ones_like(x0)
    ref = least_squares(fun, x0, jac=jac, method="lm", x_scale=x_scale, xtol=xtol, ftol=ftol,
                        max_nfev=max_nfev)
    ours = levenberg_marquardt(fun, x0, jac, diag=1.0 / x_scale, xtol=xtol, ftol=ftol,
                               max_nfev=max_nfev)
    np.testing.assert_allclose(ours.x, ref.x, rtol=LM_VS_SCIPY_REL, atol=1e-12)
    assert ours.nfev == ref.nfev


def test_levenberg_marquardt_stops_at_a_zero_residual_by_gtol():
    ours = levenberg_marquardt(_rosenbrock, np.array([1.0, 1.0]), _rosenbrock_jac,
                               diag=np.ones(2))
    assert ours.status == 4 and ours.nfev == 1

"""What the damping package uses in place of scipy.signal and scipy.stats, against them."""

from __future__ import annotations

import numpy as np
from chisel.damping.rayleighfit import rayleigh_test
from scipy.stats import chi2


def test_rayleigh_p_value_is_the_chi2_survival_function():
    residuals, sigma = np.array([1.0, -2.0, 0.5, 3.0]), np.full(4, 0.7)
    test = rayleigh_test(residuals, sigma, np.zeros(4))
    assert test.p_value == chi2.sf(test.statistic, 2)

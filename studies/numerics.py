r"""The modal assurance criterion of real mode shapes.

.. math::

    \mathrm{MAC}(a, b) = \frac{(a^\mathsf{T} b)^2}{(a^\mathsf{T} a)(b^\mathsf{T} b)}

1 for parallel shapes (whatever their scale and sign), 0 for orthogonal ones.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def mac(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """MAC(a, b) of two real shapes sampled at the same points, (n_points,) each."""
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def mac_matrix(A: NDArray[np.float64], B: NDArray[np.float64]) -> NDArray[np.float64]:
    """MAC of every column of ``A`` (n_points, m) against every column of ``B`` (n_points, n),
    (m, n)."""
    return np.array([[mac(A[:, i], B[:, j]) for j in range(B.shape[1])]
                     for i in range(A.shape[1])])

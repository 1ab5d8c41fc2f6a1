r"""Fast assembly of the elasticity K and mass M on scikit-fem bases, element block by block.

``skfem.asm`` evaluates a vector form once per pair of local dofs (900 pairs for a P2 tet, each
an array operation over all elements) and keeps every COO triplet before summing, the time and
most of the peak memory of an assembly. Here the same integrals are computed from the
*scalar* basis: with S^{ab}_{kl} = Σ_q w_q ∂_aφ_k ∂_bφ_l and m_{kl} = Σ_q w_q φ_k φ_l,

.. math::

    K_{(k a)(l b)} = \lambda S^{ab}_{kl} + \mu\,(\delta_{ab} S^{cc}_{kl} + S^{ba}_{kl}),
    \qquad M_{(k a)(l b)} = \rho\,\delta_{ab}\, m_{kl},

which is :func:`.forms.stiffness_form` and :func:`.forms.mass_form` written out
(tests compare the two to round-off). Both matrices are symmetric and are returned as their
upper triangles (what :class:`chisel.fem3d.modal.Assembly` stores). The vector dof
numbering is skfem's (``ElementVector``: local dof j is scalar function j // 3, component
j % 3), so only the scalar bases hold quadrature data (a vector P2 basis would store 30
functions with values and gradients at every point, three times the scalar one).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from chisel.fem3d.forms import Material, lame_parameters
from numpy.typing import NDArray

CHUNK_ELEMENTS = 4000  #: elements per block: ~60 MB of triplets for P2, bounded peak memory


def local_dof_map(n_local: int) -> tuple[NDArray, NDArray]:
    """(scalar function k, component a) of each local dof j of a 3-vector element.

    skfem's ``ElementVector.gbasis`` maps local dof j to scalar function j // 3, component j % 3.
    """
    j = np.arange(n_local)
    return j // 3, j % 3


def _scatter(dofs: NDArray, local: Any, n: int, n_elements: int) -> sp.csr_matrix:
    """Upper triangle (row ≤ column) of Σ_e of the local matrices (built per block by
    ``local(slice) -> (n_block, nl, nl)``): the matrices are symmetric, so the lower
    triangle's triplets are dropped before they are summed."""
    total = sp.csr_matrix((n, n))
    nl = dofs.shape[0]
    for start in range(0, n_elements, CHUNK_ELEMENTS):
        block = slice(start, min(start + CHUNK_ELEMENTS, n_elements))
        d = dofs[:, block].T.astype(np.int32)  # (n_block, nl)
        rows = np.repeat(d, nl, axis=1).ravel()
        cols = np.tile(d, (1, nl)).ravel()
        upper = rows <= cols
        total = total + sp.csr_matrix((local(block).ravel()[upper],
                                       (rows[upper], cols[upper])), shape=(n, n))
    return total


def _expand(scalar_blocks: NDArray, ks: NDArray, comps: NDArray) -> NDArray:
    """(n_block, 3, 3, n_s, n_s) component blocks to (n_block, nl, nl) in local vector order."""
    return scalar_blocks[:, comps[:, None], comps[None, :], ks[:, None], ks[None, :]]


def stiffness_matrix(dofs: Any, scalar_basis: Any, material: Material) -> sp.csr_matrix:
    """Upper triangle of K [N/m] of isotropic elasticity (λ, μ from E, ν), with a quadrature
    exact for it.

    ``dofs`` is the vector basis (its ``element_dofs`` and ``N``), ``scalar_basis`` the scalar
    basis of the same element type whose quadrature is used.
    """
    lam, mu = lame_parameters(material.youngs_modulus, material.poisson_ratio)
    ks, comps = local_dof_map(dofs.element_dofs.shape[0])
    grads = np.array([np.asarray(phi.grad) for (phi,) in scalar_basis.basis])  # (n_s, 3, e, q)
    weights = scalar_basis.dx

    def local(block: slice) -> NDArray:
        g = grads[:, :, block]
        s = np.einsum("kaeq,lbeq,eq->eabkl", g, g, weights[block], optimize=True)
        trace = np.einsum("eaakl->ekl", s)
        vec = lam * s + mu * np.swapaxes(s, 1, 2)
        vec[:, [0, 1, 2], [0, 1, 2]] += mu * trace[:, None]
        return _expand(vec, ks, comps)

    return _scatter(dofs.element_dofs, local, dofs.N, weights.shape[0])


def mass_matrix(dofs: Any, scalar_basis: Any, material: Material) -> sp.csr_matrix:
    """Upper triangle of the consistent M [kg] = ρ ∫ u·v (arguments as for
    :func:`stiffness_matrix`)."""
    ks, comps = local_dof_map(dofs.element_dofs.shape[0])
    values = np.array([np.asarray(phi) for (phi,) in scalar_basis.basis])  # (n_s, e, q)
    weights = scalar_basis.dx
    eye = np.eye(3)

    def local(block: slice) -> NDArray:
        v = values[:, block]
        m = material.density * np.einsum("keq,leq,eq->ekl", v, v, weights[block], optimize=True)
        vec = eye[None, :, :, None, None] * m[:, None, None]
        return _expand(vec, ks, comps)

    mass = _scatter(dofs.element_dofs, local, dofs.N, weights.shape[0])
    mass.eliminate_zeros()  # the component-coupling blocks: 2/3 of the entries, all exact zeros
    return mass

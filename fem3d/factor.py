"""Sparse symmetric factorizations for shift-invert: MKL PARDISO (with inertia) or SuperLU.

PARDISO (MKL's ``mkl_rt``, which pypardiso depends on) factorizes A = K − σM once as a
symmetric indefinite LDLᵀ (matrix type −2, from the upper triangle, zero-based, no copies) and
then only back-substitutes. The factor's inertia gives the number of negative eigenvalues of A,
i.e. by Sylvester's law the number of eigenvalues of K x = λ M x below σ: the missed-mode check
of :mod:`chisel.fem3d.axial`.

pypardiso's own ``solve`` compares or hashes the whole matrix on every call and converts the
index arrays each time, so the ctypes call is made here with arrays converted once.
SuperLU (``scipy.sparse.linalg.splu``) is kept for comparison in the benchmark; it gives no
inertia.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
from collections.abc import Iterator
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

_SYMMETRIC_INDEFINITE = -2  #: PARDISO matrix type: real symmetric indefinite
FACTORIZATIONS = ("pardiso", "superlu")


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run OpenBLAS (numpy's and scipy's) on one thread inside the block, MKL untouched.

    ARPACK's vector operations are tiny: OpenBLAS threads would only spin beside MKL's
    (PARDISO's) and take their cores.
    """
    from threadpoolctl import ThreadpoolController

    with ThreadpoolController().select(internal_api="openblas").limit(limits=1):
        yield


def _iparm() -> NDArray[np.int32]:
    """PARDISO control parameters: MKL's defaults, except no iterative refinement and a
    variable-block (VBSR) factor.

    MKL's default refines every solution twice, tripling the cost of each back-substitution
    that ``eigsh`` asks for, on factors that need none (no perturbed pivots). iparm(37) = −90
    lets PARDISO group rows with ≥ 90 % identical sparsity (a node's three displacement
    components) into blocks: a smaller factor, made faster, with the same inertia and
    solutions.
    """
    iparm = np.zeros(64, dtype=np.int32)
    iparm[0] = 1  # supply the values below
    iparm[1] = 2  # fill-in reducing ordering: METIS nested dissection
    iparm[7] = 0  # iterative refinement only after perturbed pivots
    iparm[9] = 8  # pivot perturbation 1e-8 (counted in iparm(14))
    iparm[20] = 1  # Bunch-Kaufman 1x1 and 2x2 pivoting (symmetric indefinite)
    iparm[34] = 1  # zero-based ia, ja (scipy's own arrays)
    iparm[36] = -90  # variable block rows: rows with >= 90 % identical pattern share a block
    return iparm


def _mkl_rt_path() -> str | None:
    """The ``mkl_rt`` shared library: ``$PYPARDISO_MKL_RT``, the one the ``mkl`` wheel
    installed (its file list), or the loader's search path; None: not found this way."""
    import os
    from ctypes.util import find_library
    from importlib.metadata import PackageNotFoundError, distribution

    if os.environ.get("PYPARDISO_MKL_RT"):
        return os.environ["PYPARDISO_MKL_RT"]
    try:
        files = distribution("mkl").files or []
    except PackageNotFoundError:
        files = []
    found = sorted((f for f in files if f.name.startswith("libmkl_rt.so")
                    or f.name.startswith("mkl_rt")), key=lambda f: len(f.name))
    if found:
        return str(found[0].locate())
    return find_library("mkl_rt")


@functools.cache
def _mkl_pardiso() -> tuple[Any, Any]:
    """MKL's ``pardiso`` function and the handle's pointer type, located once.

    Without importing pypardiso: its import and every solver it builds search the whole
    environment for MKL with a recursive glob (about 1 s each here). Its search is the
    fallback where :func:`_mkl_rt_path` finds nothing."""
    path = _mkl_rt_path()
    if path is None:
        from pypardiso import PyPardisoSolver

        solver = PyPardisoSolver()
        return solver._mkl_pardiso, solver._pt_type
    pointer = (ctypes.c_int64, np.int64) if ctypes.sizeof(ctypes.c_void_p) == 8 \
        else (ctypes.c_int32, np.int32)
    return ctypes.CDLL(path).pardiso, pointer


class PardisoFactor:
    """LDLᵀ of a symmetric sparse matrix by MKL PARDISO; call :meth:`release` when done.

    ``upper`` is the matrix's upper triangle in CSR (:func:`upper_triangle`); its arrays are
    handed to PARDISO as they are (zero-based), without copies.
    """

    def __init__(self, upper: sp.csr_matrix) -> None:
        upper.sort_indices()
        if not np.diff(upper.indptr).all():
            raise ValueError("matrix has an empty row: it is singular (unconstrained DOFs?)")
        self._mtype = _SYMMETRIC_INDEFINITE
        self._pardiso, self._pt_type = _mkl_pardiso()
        self._pt = np.zeros(64, dtype=self._pt_type[1])  #: PARDISO's handle of this factor
        self._iparm = _iparm()
        self._perm = np.zeros(0, dtype=np.int32)
        self.n = upper.shape[0]
        self._data = np.ascontiguousarray(upper.data, dtype=np.float64)
        self._ia = np.ascontiguousarray(upper.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(upper.indices, dtype=np.int32)
        self.n_solves = 0
        self._call(12, np.zeros(self.n))

    def refactor(self, upper: sp.csr_matrix) -> None:
        """Factorize ``upper`` in place of the current matrix: only the numerical phase when its
        sparsity pattern is the one analysed (K − σ'M after K − σM), the ordering and symbolic
        analysis again otherwise."""
        upper.sort_indices()
        same = np.array_equal(upper.indptr, self._ia) and np.array_equal(upper.indices, self._ja)
        self._data = np.ascontiguousarray(upper.data, dtype=np.float64)
        if same:
            self._call(22, np.zeros(self.n))
            return
        self.release()
        self._ia = np.ascontiguousarray(upper.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(upper.indices, dtype=np.int32)
        self._call(12, np.zeros(self.n))

    def _call(self, phase: int, b: NDArray[np.float64]) -> NDArray[np.float64]:
        b = np.asfortranarray(b, dtype=np.float64)
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        i32, f64 = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
        self._pardiso(
            self._pt.ctypes.data_as(ctypes.POINTER(self._pt_type[0])),
            ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(self._mtype)), ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(self.n)), self._data.ctypes.data_as(f64),
            self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
            self._perm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),
            self._iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
            b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(error),
        )
        if error.value != 0:
            raise RuntimeError(f"PARDISO failed in phase {phase} with error {error.value}")
        return np.ascontiguousarray(x)

    @property
    def negative_eigenvalues(self) -> int:
        """Number of negative eigenvalues of A (PARDISO iparm(23), from the LDLᵀ inertia)."""
        return int(self._iparm[22])

    @property
    def perturbed_pivots(self) -> int:
        """Pivots PARDISO had to perturb (iparm(14)); the inertia is exact only when 0."""
        return int(self._iparm[13])

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """x = A⁻¹ b."""
        self.n_solves += 1
        return self._call(33, b)

    def release(self) -> None:
        """Free PARDISO's memory for this factor."""
        if self._pt.any():
            self._call(-1, np.zeros(self.n))
            self._pt[:] = 0


class SuperLUFactor:
    """LU of a sparse matrix by SuperLU (scipy), the default path of ``eigsh``."""

    def __init__(self, A: sp.spmatrix) -> None:
        from scipy.sparse.linalg import splu

        self.n = A.shape[0]
        self._lu = splu(sp.csc_matrix(A))
        self.n_solves = 0

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """x = A⁻¹ b."""
        self.n_solves += 1
        return self._lu.solve(np.asarray(b, dtype=np.float64))

    def release(self) -> None:
        """Drop the factor."""
        self._lu = None


def factorize(K: sp.csr_matrix, M: sp.csr_matrix, sigma: float, *,
              method: str = "pardiso") -> Any:
    """Factorize K − σM, given the upper triangles of K and M, with ``method``: ``pardiso``
    (reads the upper triangle only) or ``superlu`` (the full matrix, rebuilt)."""
    if method == "pardiso":
        return PardisoFactor(K - sigma * M)
    if method == "superlu":
        return SuperLUFactor(full_from_upper(K - sigma * M))
    raise ValueError(f"factorization must be one of {FACTORIZATIONS}, got {method!r}")


class ShiftedFactors:
    """PARDISO factors of K − σM for one σ after another, on one ordering and symbolic
    analysis (the pattern of K − σM is the same for every σ): the inertia count at a cutoff
    and the shift of the Lanczos iteration share it. Use as a context manager.

    ``K`` and ``M`` are upper triangles; the factor :meth:`at` returns is valid until the next
    call of :meth:`at`.
    """

    def __init__(self, K: sp.csr_matrix, M: sp.csr_matrix) -> None:
        self._K, self._M = K, M
        self._factor: PardisoFactor | None = None

    def at(self, sigma: float) -> PardisoFactor:
        """The factor of K − ``sigma`` M."""
        if self._factor is None:
            self._factor = PardisoFactor(self._K - sigma * self._M)
        else:
            self._factor.refactor(self._K - sigma * self._M)
        return self._factor

    def inertia_below(self, sigma: float) -> int:
        """Number of eigenvalues λ < ``sigma`` of K x = λ M x (Sylvester inertia of K − σM).

        Raises
        ------
        RuntimeError
            If PARDISO perturbed pivots, so that the count could be wrong.
        """
        factor = self.at(sigma)
        if factor.perturbed_pivots:
            raise RuntimeError(
                f"inertia of K - sigma M at sigma = {sigma:.6g} is unreliable: "
                f"{factor.perturbed_pivots} perturbed pivots (sigma too close to an eigenvalue)"
            )
        return factor.negative_eigenvalues

    def __enter__(self) -> ShiftedFactors:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._factor is not None:
            self._factor.release()
            self._factor = None


def upper_triangle(A: sp.csr_matrix) -> sp.csr_matrix:
    """The upper triangle (diagonal included) of a CSR matrix, by masking its own arrays.

    ``scipy.sparse.triu`` goes through COO with int64 row and column arrays: 3x the memory of
    the matrix at 68k P2 dofs, the peak of the whole solve.
    """
    A = sp.csr_matrix(A)
    rows = np.repeat(np.arange(A.shape[0], dtype=np.int32), np.diff(A.indptr))
    keep = A.indices >= rows
    del rows
    counts = np.add.reduceat(keep, A.indptr[:-1]) if A.nnz else np.zeros(A.shape[0], int)
    counts[np.diff(A.indptr) == 0] = 0
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(A.indptr.dtype)
    return sp.csr_matrix((A.data[keep], A.indices[keep], indptr), shape=A.shape)


def full_from_upper(U: sp.csr_matrix) -> sp.csr_matrix:
    """The symmetric matrix U + Uᵀ − diag(U) whose upper triangle is ``U``."""
    return sp.csr_matrix(U + U.T - sp.diags(U.diagonal()))


def symmetric_product(U: sp.csr_matrix, X: NDArray[np.float64],
                      diagonal: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """A X for the symmetric A with upper triangle ``U``: U X + Uᵀ X − diag(U) X
    (``diagonal``: U's diagonal, if already extracted)."""
    d = U.diagonal() if diagonal is None else diagonal
    return U @ X + U.T @ X - (d[:, None] * X if X.ndim == 2 else d * X)


def symmetric_operator(U: sp.csr_matrix) -> Any:
    """A as a ``LinearOperator`` from its upper triangle ``U`` (no full copy; the diagonal
    extracted once, not per product)."""
    from scipy.sparse.linalg import LinearOperator

    d = U.diagonal()
    return LinearOperator(U.shape, matvec=lambda x: symmetric_product(U, x, d),
                          matmat=lambda X: symmetric_product(U, X, d), dtype=U.dtype)


def count_eigenvalues_below(K: sp.csr_matrix, M: sp.csr_matrix, sigma: float) -> int:
    """Number of eigenvalues λ < ``sigma`` of K x = λ M x (Sylvester inertia of K − σM), given
    the upper triangles of K and M (:meth:`ShiftedFactors.inertia_below`, which raises
    ``RuntimeError`` on perturbed pivots)."""
    with ShiftedFactors(K, M) as factors:
        return factors.inertia_below(sigma)

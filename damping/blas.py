"""One BLAS thread for the identification's linear algebra.

Its matrices are small (a 320 × 320 Gram matrix, N × 2K Jacobians): a second BLAS thread saves
little on an idle machine, and on a busy one (more runnable threads than cores) OpenBLAS's
threads wait on each other: a 4096-sample ESPRIT step took 0.9–8 s with two threads and 0.1 s
with one on this project's shared 2-core machine.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits

BLAS_THREADS = 1  #: threads given to BLAS inside :func:`one_blas_thread`

one_blas_thread = threadpool_limits.wrap(limits=BLAS_THREADS, user_api="blas")

"""BLAS threading for the small dense products of a simulation.

Every matrix here is small (tens to a few hundred rows): OpenBLAS's threads cost more than they save, and
on a 2-core machine they busy-wait on the core another job (a study worker, Exudyn) needs. Measured: the
recorded states of a drain (``q[:, cols] @ M.T``, 800 samples x 72) doubled the CPU time of a quick-start
step (433 against 213 µs); batched complex solves of order 125 were 27x slower (19.4 s against 0.73 s).
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def one_blas_thread() -> threadpool_limits:
    """Context manager: BLAS (and LAPACK) on one thread inside it."""
    return threadpool_limits(1, user_api="blas")

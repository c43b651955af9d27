"""Where a batch's chunks run: in this process, on a local process pool, or on a Dask cluster.

An executor is one method, :meth:`Executor.map_unordered`: call ``fn`` on every job and yield
``(index, result)`` as each finishes, in any order. The caller puts results back in job order,
so the rows never depend on the engine, the worker count or the finishing order; each chunk is
seeded by the plan alone (:mod:`.batch`). Another engine (Ray, an MPI pool) is one more class
with that method.

Dask is imported only inside :meth:`DaskExecutor.map_unordered`, so ``remus-sim`` starts as fast
without it and runs without it installed; it is the optional extra ``cluster`` of remus_mission.
"""
from __future__ import annotations

import math
import multiprocessing
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Protocol, Sequence, TypeVar

__all__ = ['DaskExecutor', 'Executor', 'ExecutorError', 'PoolExecutor', 'SerialExecutor',
           'local_executor']

J = TypeVar('J')
R = TypeVar('R')

INSTALL_HINT = "pip install 'remus_mission[cluster]' (or: pip install dask distributed)"
"""What to install for ``--executor dask``; the same extra on the workers."""


class ExecutorError(Exception):
    """An executor that cannot run (engine not installed, scheduler not answering, no workers);
    the message names the address or package and what to do."""


class Executor(Protocol):
    """Runs a batch's chunks somewhere (module docstring)."""

    def map_unordered(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[tuple[int, R]]:
        """``(i, fn(jobs[i]))`` for every ``i``, each once, as they finish (any order)."""
        ...


@dataclass(frozen=True)
class SerialExecutor:
    """Every job in this process, in order: no start-up cost, the reference for the others."""

    def map_unordered(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[tuple[int, R]]:
        for i, job in enumerate(jobs):
            yield i, fn(job)


@dataclass(frozen=True)
class PoolExecutor:
    """A ``spawn`` process pool of ``workers`` on this machine (spawn: no forked numpy or thread
    state in the workers). Results come back in job order, as ``imap`` gives them."""

    workers: int

    def map_unordered(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[tuple[int, R]]:
        ctx = multiprocessing.get_context('spawn')
        with ctx.Pool(min(self.workers, len(jobs))) as pool:
            yield from enumerate(pool.imap(fn, jobs))


def local_executor(workers: int, jobs: int) -> Executor:
    """The local engine for ``workers`` processes and ``jobs`` chunks: serial when either is 1
    (a pool would only add its start-up), else a process pool."""
    if workers < 1:
        raise ExecutorError(f'--workers must be >= 1, got {workers}')
    return SerialExecutor() if workers == 1 or jobs == 1 else PoolExecutor(workers)


@dataclass(frozen=True)
class DaskExecutor:
    """The chunks as futures on a Dask distributed cluster.

    ``scheduler`` is its address (``tcp://host:8786``); ``None`` starts a ``LocalCluster`` of
    ``workers`` processes (one thread each; the default one per core) for this call only.
    ``timeout`` [s] bounds connecting and waiting for the first worker. A worker lost mid-batch
    has its chunks rescheduled by the scheduler (up to its ``allowed-failures``); ``retries``
    reruns a chunk that raised, since a chunk is a pure function of its job.
    """

    scheduler: str | None = None
    workers: int | None = None
    timeout: float = 10.0
    retries: int = 2

    def map_unordered(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[tuple[int, R]]:
        distributed = _import_distributed()
        cluster = self._local_cluster(distributed) if self.scheduler is None else None
        try:
            client = self._connect(distributed, cluster)
            with client:
                futures = client.map(fn, list(jobs), pure=False, retries=self.retries)
                index = {f.key: i for i, f in enumerate(futures)}
                for fut in distributed.as_completed(futures):
                    yield index[fut.key], self._result(distributed, fut, index[fut.key])
        finally:
            if cluster is not None:
                cluster.close()

    def _result(self, distributed: Any, fut: Any, i: int) -> Any:
        try:
            return fut.result()
        except distributed.KilledWorker:
            raise ExecutorError(f'chunk {i} was running on every worker that died (the '
                                "scheduler's allowed-failures); check the workers' logs and "
                                'memory') from None

    def _local_cluster(self, distributed: Any) -> Any:
        n = self.workers or multiprocessing.cpu_count()
        # No dashboard; its HTTP server (always started) on a free loopback port, so a second
        # cluster on this machine neither clashes nor warns.
        return distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        host='127.0.0.1', dashboard_address=None,
                                        scheduler_kwargs={'dashboard_address': '127.0.0.1:0'})

    def _connect(self, distributed: Any, cluster: Any) -> Any:
        where = self.scheduler if cluster is None else cluster.scheduler_address
        try:
            client = distributed.Client(cluster if cluster is not None else where,
                                        timeout=self.timeout)
        except (OSError, TimeoutError):
            raise ExecutorError(f'no Dask scheduler answered at {where} within '
                                f'{self.timeout:g} s (--scheduler-timeout)') from None
        try:
            client.wait_for_workers(1, timeout=self.timeout)
        except (OSError, TimeoutError):
            client.close()
            raise ExecutorError(f'the Dask scheduler at {where} has no worker after '
                                f'{self.timeout:g} s; start one: dask worker {where}') from None
        return client


def _import_distributed() -> Any:
    """``dask.distributed``, or an :class:`ExecutorError` saying what to install."""
    try:
        import distributed
    except ImportError:
        raise ExecutorError(f'--executor dask needs dask.distributed, which is not installed: '
                            f'{INSTALL_HINT}') from None
    return distributed


def check_timeout(timeout: float) -> float:
    """A usable ``--scheduler-timeout`` (finite, > 0) or an :class:`ExecutorError`."""
    if not (math.isfinite(timeout) and timeout > 0):
        raise ExecutorError(f'--scheduler-timeout must be > 0 s, got {timeout}')
    return timeout


__all__ += ['INSTALL_HINT', 'check_timeout']

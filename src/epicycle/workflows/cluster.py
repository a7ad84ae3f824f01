"""Independent tasks on a dask.distributed cluster, one task per item, results as they come.

:func:`connected` connects to an existing cluster (a scheduler's address) or starts a
local one (:func:`local_cluster`: N worker processes of one thread each), and
:func:`completed` runs a function on each item of a list there. Each item is its own
task, so no worker holds a batch of them. A task whose function raises is run again up to
``retries`` times; a task whose worker dies (killed, out of memory) is given to another
worker by the scheduler, up to its ``allowed-failures`` (:data:`ALLOWED_FAILURES` for a
local cluster). Results are yielded in the order they finish, with the item, to the one
process that asked: that process alone writes files, so a worker that dies never leaves
anything half-done behind it, and a task run twice cannot race itself.

>>> def square(x):
...     return x * x
>>> with connected() as client:  # connected(workers=2): the same on two worker processes
...     done = sorted((item, value) for item, value, _ in completed(square, [1, 2, 3], client))
>>> done
[(1, 1), (2, 4), (3, 9)]
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import secrets
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from epicycle.dynamics.threads import one_blas_thread
from epicycle.errors import EpicycleError

__all__ = [
    "ALLOWED_FAILURES", "ClusterError", "check_address", "completed", "connected", "dask_setup",
    "local_cluster",
]  # fmt: skip

Item = TypeVar("Item")

#: Worker deaths a task may be part of before a local cluster's scheduler gives up on it
#: (distributed's ``distributed.scheduler.allowed-failures``).
ALLOWED_FAILURES = 3
#: Seconds to wait for a scheduler that was named, and for a cluster to close.
CONNECT_TIMEOUT_S = 10
CLOSE_TIMEOUT_S = 10
#: How a local cluster's nannies start their worker processes: forked on Linux, where a
#: fork starts with what this process has imported (measured: a cluster of 2 up in 0.8 s
#: and its first task at once, against 3-10 s and 0.8-2.9 s of imports per worker
#: spawned, at load averages of 3-6 on 2 cores); spawned elsewhere (macOS's system
#: libraries are not safe to fork, Windows cannot). h5py and Zarr take their locks over
#: a fork; the tasks set their own BLAS threads (:func:`on_one_blas_thread`).
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
#: The thread pool distributed runs large messages' (de)serialisation in (over
#: ``distributed.comm.offload``, 10 MiB) and its scheduler every graph's ordering. Its one
#: thread starts in whichever process first offloads, so this process has it from the
#: first task it gives a local cluster on. A fork copies the pool's note that it has an
#: idle thread but not the thread: in a worker forked after that (a second cluster in this
#: process, a worker restarted after one died) the pool never runs what it is given, and
#: the worker's first result over 10 MiB waits for ever, neither worker nor caller using a
#: CPU (as a sweep of 20 s records in batches did). :func:`_fresh_offload_pool` gives each
#: forked process a pool of its own.
_OFFLOAD_POOL = ("distributed.utils", "_offload_executor")
#: What a local cluster does beside the tasks, cut down: on one worker it runs on the idle
#: second core, on two it takes time from the simulations. The scheduler and the nannies
#: live in this process, which also writes the records; their periodic checks took 4.7 %
#: of a core on an idle cluster of 2 at distributed's intervals (0.5 s, 0.1 s and 20 ms),
#: 0.9 % at these (the memory check is how a nanny restarts a worker near its memory
#: limit). Each worker's statistical profiler (100 samples a second of the task's stack,
#: for the dashboard's profile page) took 10-11 % of the worker's CPU during a simulation
#: on the loaded machine, 1.5 % without it.
_QUIET_POLLING = {
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.profile.enabled": False,
}
#: Seconds a local worker still simulating when its cluster closes (after Ctrl-C) is given
#: to stop before it is killed (it has nothing to save: the results are the caller's).
WORKER_STOP_S = 1.0


class ClusterError(EpicycleError, RuntimeError):
    """A cluster that cannot be reached or started; the message names it."""


def check_address(address: str) -> str:
    """``address`` if it is a scheduler's address (``tcp://host:8786``, ``host:8786``),
    else a :class:`ClusterError` saying what is wrong with it: told before anything runs,
    not as a connection's traceback.

    >>> check_address("tcp://127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    >>> check_address("http://127.0.0.1:8786")
    Traceback (most recent call last):
    ...
    epicycle.workflows.cluster.ClusterError: 'http://127.0.0.1:8786' is not a Dask ...
    """
    from distributed.comm import registry
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        registry.get_backend(scheme)
        if scheme != "inproc":
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        reason = str(exc).split(" (known")[0] + (" ..." if "(known" in str(exc) else "")
        raise ClusterError(
            f"{address!r} is not a Dask scheduler's address ({reason}); write "
            "tcp://host:port, e.g. tcp://127.0.0.1:8786"
        ) from None
    return address


def on_one_blas_thread(function: Callable[..., Any], *args: Any) -> Any:
    """``function(*args)`` with every BLAS library on one thread (see
    :mod:`epicycle.dynamics.threads`): a worker's task must not spin BLAS threads on the
    cores of the other workers, whatever the cluster's environment says."""
    with one_blas_thread():
        return function(*args)


def dask_setup(worker: Any) -> None:
    """Run in each worker process of a :func:`local_cluster` as it starts (distributed's
    preload): it ignores Ctrl-C. The workers share the terminal's process group with the
    process that started them, so a Ctrl-C reaches them too; that process stops them, and
    a worker stopping by itself would only print its tracebacks."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def local_cluster(workers: int) -> Iterator[Any]:
    """A ``distributed.LocalCluster`` of ``workers`` processes with one thread each, its
    dashboard on any free port, quiet logs, :data:`ALLOWED_FAILURES` worker deaths per
    task and workers that leave Ctrl-C to it (:func:`dask_setup`), started by
    :data:`START_METHOD`; closed on exit. The settings hold for the cluster's life, so a
    worker that dies is started again the same way. A forked worker gets distributed's
    offload pool anew (:data:`_OFFLOAD_POOL`: the one it inherits may never run)."""
    import dask
    from distributed import LocalCluster

    if START_METHOD == "fork":
        _fork_hook()
    settings = {
        "distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
        "distributed.worker.multiprocessing-method": START_METHOD,
        **_QUIET_POLLING,
    }
    with dask.config.set(settings):
        try:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                silence_logs=logging.CRITICAL, preload=[__name__],
            )  # fmt: skip
        except Exception as exc:  # a worker process that died or timed out while starting
            raise ClusterError(
                f"cannot start a local Dask cluster of {workers} worker process(es): "
                f"{type(exc).__name__}: {exc}"
            ) from None
        try:
            yield cluster
        finally:
            with _quiet():
                cluster.sync(_stop_workers, cluster)
                cluster.close(timeout=CLOSE_TIMEOUT_S)


def _fresh_offload_pool() -> None:
    """In a process just forked from this one: distributed's offload pool
    (:data:`_OFFLOAD_POOL`) replaced by a new one, whose thread starts when it is first
    given work."""
    from concurrent.futures import ThreadPoolExecutor

    module, name = _OFFLOAD_POOL
    utils = sys.modules.get(module)
    if isinstance(getattr(utils, name, None), ThreadPoolExecutor):
        setattr(utils, name, ThreadPoolExecutor(max_workers=1, thread_name_prefix="Dask-Offload"))


@functools.cache
def _fork_hook() -> None:
    """:func:`_fresh_offload_pool` run in every process forked from this one (registered
    once: a fork hook cannot be taken back, and it costs a forked process nothing else)."""
    os.register_at_fork(after_in_child=_fresh_offload_pool)


async def _stop_workers(cluster: Any) -> None:
    """Close a local cluster's nannies at once, each killing its worker process after
    :data:`WORKER_STOP_S` (a cluster's own close lets a running task go on for 4 s)."""
    import asyncio

    await asyncio.gather(*(nanny.close(timeout=WORKER_STOP_S / 0.8)
                           for nanny in list(cluster.workers.values())))  # fmt: skip


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Closing a cluster whose workers were killed or interrupted logs errors that say
    nothing a user can act on; they are dropped, and so is a close that times out."""
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        with contextlib.suppress(Exception):
            yield
    finally:
        logger.setLevel(level)


@contextlib.contextmanager
def connected(*, workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A ``distributed.Client`` of a local cluster of ``workers`` processes (started here,
    stopped on exit) or of the existing cluster at ``scheduler`` (``tcp://host:8786``;
    its workers need epicycle installed, not the files of the caller); ``None`` (run
    here) without either. A local cluster's workers are spawned where they are not forked
    (:data:`START_METHOD`): a script that starts one needs the
    ``if __name__ == "__main__":`` guard.

    Raises
    ------
    ClusterError
        If the scheduler cannot be reached (within :data:`CONNECT_TIMEOUT_S`).
    """
    from distributed import Client

    if workers is None and scheduler is None:
        yield None
        return
    with contextlib.ExitStack() as stack:
        address = scheduler if scheduler is not None else stack.enter_context(
            local_cluster(workers or 1))  # fmt: skip
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except Exception as exc:  # refused, timed out, or not a scheduler there
            raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            with _quiet():
                client.close(timeout=CLOSE_TIMEOUT_S)


def _here(
    function: Callable[[Item], Any], items: Sequence[Item]
) -> Iterator[tuple[Item, Any, BaseException | None]]:
    with one_blas_thread():
        for item in items:
            try:
                result = function(item)
            except Exception as exc:  # reported with its item, as a cluster's task is
                yield item, None, exc
            else:
                yield item, result, None


def completed(
    function: Callable[[Item], Any],
    items: Sequence[Item],
    client: Any = None,
    *,
    retries: int = 2,
    name: str = "task",
) -> Iterator[tuple[Item, Any, BaseException | None]]:
    """``(item, function(item), None)`` for each item as its task finishes, or
    ``(item, None, error)`` for a task that failed for good.

    Parameters
    ----------
    function
        Run once per item with one BLAS thread; on a cluster it and the items must
        pickle (a module-level function, plain data).
    items
        One task each.
    client
        The cluster's client (:func:`connected`); ``None`` runs the items here, one
        after another (and does not retry them).
    retries
        Times a task whose function raised is run again on a cluster.
    name
        The tasks' key prefix, as the cluster's dashboard shows them.

    Closing the iterator (or an exception in the loop over it, Ctrl-C included) cancels
    the tasks left.
    """
    if client is None:
        yield from _here(function, items)
        return
    from distributed import as_completed

    run = secrets.token_hex(4)  # a shared scheduler takes two tasks of one key for one
    futures = {
        client.submit(on_one_blas_thread, function, item, key=f"{name}-{i}-{run}",
                      retries=retries, pure=False): item
        for i, item in enumerate(items)
    }  # fmt: skip
    try:
        for future in as_completed(futures, loop=client.loop):
            item = futures[future]
            # a result held by a worker that died is lost and its task run again: the
            # future comes here neither finished nor failed, and exception() waits for the
            # rerun (None when it succeeds)
            error = None if future.status == "finished" else future.exception()
            if error is None:
                yield item, future.result(), None
            else:
                yield item, None, error
            future.release()  # its result is not needed on the cluster any more
    finally:
        with _quiet():
            client.cancel(list(futures), force=True)

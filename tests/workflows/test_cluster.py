"""Independent tasks, one per item, here or on a dask.distributed cluster."""

from __future__ import annotations

import pytest

from epicycle.workflows import cluster
from epicycle.workflows.cluster import ClusterError, completed, connected, local_cluster


def _inverse(x: float) -> float:
    return 1.0 / x


def _bytes(size: int) -> bytes:
    return bytes(size)


def _blas_threads(_: object) -> list[int]:
    """The thread counts of the BLAS libraries as a task sees them."""
    from threadpoolctl import threadpool_info

    return [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]


def test_each_item_comes_back_once_with_its_result_or_its_error():
    results = list(completed(_inverse, [1.0, 0.0, 4.0]))
    assert [(item, value) for item, value, error in results if error is None] == [
        (1.0, 1.0), (4.0, 0.25),
    ]  # fmt: skip
    failed = [(item, error) for item, _, error in results if error is not None]
    assert len(failed) == 1
    assert failed[0][0] == 0.0
    assert isinstance(failed[0][1], ZeroDivisionError)


def test_tasks_run_here_on_one_blas_thread():
    [(_, threads, error)] = list(completed(_blas_threads, [None]))
    assert error is None
    assert threads and set(threads) == {1}


@pytest.mark.slow
def test_tasks_on_a_local_cluster_run_on_one_blas_thread_and_report_errors():
    with connected(workers=1) as client:
        results = {item: (value, error) for item, value, error in
                   completed(_inverse, [2.0, 0.0], client, retries=0)}  # fmt: skip
        [(_, threads, error)] = list(completed(_blas_threads, [None], client))
    assert results[2.0] == (0.5, None)
    assert isinstance(results[0.0][1], ZeroDivisionError)
    assert error is None
    assert threads and set(threads) == {1}


def test_workers_forked_after_a_task_send_results_over_the_offload_size():
    # distributed (de)serialises a message over distributed.comm.offload in a thread pool,
    # whose thread the scheduler (here, in this process) starts at its first task; a
    # worker forked after that (one that died, started again) once waited for ever to
    # send such a result
    import dask
    from dask.utils import parse_bytes
    from distributed import Client

    size = parse_bytes(dask.config.get("distributed.comm.offload")) + 2**20
    with local_cluster(2) as workers, Client(workers, set_as_default=False) as client:
        for _ in range(2):  # the second time, from workers forked after the first tasks
            futures = [client.submit(_bytes, size, pure=False) for _ in range(2)]
            assert [len(f.result(timeout=30)) for f in futures] == [size, size]
            client.restart()


def test_a_scheduler_that_cannot_be_reached_is_named(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 0.5)  # nothing listens on port 9
    with pytest.raises(
        ClusterError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1:9"
    ):
        with connected(scheduler="tcp://127.0.0.1:9"):
            pass


def test_a_local_cluster_that_cannot_start_is_a_one_line_error(monkeypatch):
    import distributed

    def nanny_died(**kwargs):  # as when a worker process is killed while it starts
        raise RuntimeError("Nanny failed to start.")

    monkeypatch.setattr(distributed, "LocalCluster", nanny_died)
    with pytest.raises(ClusterError, match=r"cannot start a local Dask cluster of 2 worker"):
        with connected(workers=2):
            pass

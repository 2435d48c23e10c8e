"""A Dask LocalCluster for a study on this machine (the optional [dask]
extra): one thread a worker process, so that workers do not compete for
cores with each other's numba threads."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def local_dask(workers: int) -> tuple[Any, Callable[[], None]]:
    """(client, close): a ``distributed.Client`` on a LocalCluster of
    ``workers`` one-thread processes (no fixed dashboard port), and the
    function that closes both. Dask is imported here only."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    client = Client(cluster)

    def close() -> None:
        client.close()
        cluster.close()
    return client, close

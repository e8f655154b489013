"""Where a campaign's runs execute: in this process (tests, debugging) or on Dask.

Both executors have one method, :meth:`map_unordered` (results as they complete, in any
order), and are context managers.  :class:`DaskExecutor` starts a ``LocalCluster`` (one
process per worker, one thread each: the runs are CPU-bound Python and CasADi, and a
process pool is what Dask's distributed scheduler gives) or connects to a running
scheduler by address; tasks are plain data (the campaign and a case), never solver
objects.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from ..errors import CampaignError

__all__ = ["SerialExecutor", "DaskExecutor", "executor"]


class SerialExecutor:
    """Runs every task here, in order."""

    workers = 1

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: Any) -> None:
        return None

    def map_unordered(self, fn: Callable[..., Any], items: Iterable[Any], *args: Any) -> Iterator[Any]:
        """``fn(*args, item)`` for each item, as it completes."""
        for item in items:
            yield fn(*args, item)

    def describe(self) -> str:
        return "serial (in process)"


class DaskExecutor:
    """Runs tasks on Dask distributed: a new LocalCluster of ``workers`` processes (default:
    the machine's cores), or the scheduler at ``address``, waiting at most
    ``connect_timeout_s`` [s] for it."""

    def __init__(self, workers: int | None = None, address: str | None = None,
                 connect_timeout_s: float = 10.0) -> None:
        if (isinstance(connect_timeout_s, bool) or not isinstance(connect_timeout_s, (int, float))
                or not 0 < connect_timeout_s < math.inf):
            raise CampaignError(f"connect_timeout_s = {connect_timeout_s!r}: expected a positive, finite time [s]")
        self._timeout = float(connect_timeout_s)
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise CampaignError(f"workers = {workers!r}: expected an integer >= 1")
        if address is not None and workers is not None:
            raise CampaignError("--workers is for a LocalCluster; a --scheduler's cluster has its own workers")
        self._workers, self._address = workers, address
        self.client = None
        self.cluster = None
        self._depth = 0  # nested entries share the outermost's cluster

    def __enter__(self) -> DaskExecutor:
        from dask.distributed import Client, LocalCluster

        if self._depth > 0:
            # already entered (run_campaign enters the executor it is handed): the same
            # cluster, its workers' design caches warm, not a second cluster started
            self._depth += 1
            return self

        # the scheduler's and nannies' INFO lines (start, retire, close) are not the user's news
        logging.getLogger("distributed").setLevel(logging.ERROR)
        if self._address is not None:
            _check_address(self._address)
            try:
                self.client = Client(self._address, timeout=f"{self._timeout}s")
            except ValueError as exc:  # not an address at all (distributed's parser)
                raise CampaignError(f"--scheduler {self._address!r}: not a scheduler address ({exc}); expected "
                                    "e.g. tcp://10.0.0.5:8786") from None
            except (OSError, TimeoutError) as exc:
                raise CampaignError(f"--scheduler {self._address!r}: cannot connect ({exc})") from None
        else:
            n = self._workers or os.cpu_count() or 1
            # one thread per worker process; the dashboard on a free port (8787 may be taken)
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=":0", silence_logs=40)
            self.client = Client(self.cluster)
        self._depth = 1
        return self

    def __exit__(self, *exc: Any) -> None:
        self._depth -= 1
        if self._depth > 0:
            return
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        self.client = self.cluster = None

    @property
    def workers(self) -> int:
        assert self.client is not None, "use DaskExecutor as a context manager"
        return len(self.client.scheduler_info().get("workers", {}))

    def map_unordered(self, fn: Callable[..., Any], items: Iterable[Any], *args: Any) -> Iterator[Any]:
        """``fn(*args, item)`` for each item on the cluster, yielded as each completes."""
        from dask.distributed import as_completed

        assert self.client is not None, "use DaskExecutor as a context manager"
        # hash=False: a unique key per map.  With the content hash, a second campaign run on
        # the same cluster re-scattered under the key the first run's futures were still
        # releasing, and its tasks were cancelled for "lost dependencies" (seen in CI).
        shared = [self.client.scatter(a, broadcast=True, hash=False) for a in args]
        futures = [self.client.submit(fn, *shared, item, pure=False) for item in items]
        for fut in as_completed(futures):
            yield fut.result()
            fut.release()

    def describe(self) -> str:
        where = self._address or "LocalCluster"
        return f"Dask ({where}, {self.workers} workers)"


def _check_address(address: str) -> None:
    """Refuse an address that cannot name a scheduler before a client is started for it.

    A Client started for a malformed address only fails once its IO loop runs, and on a
    loaded machine that loop's own 10 s start-up wait can fail first (an AssertionError
    from inside distributed, seen in CI); distributed's parser answers at once."""
    from distributed.comm.addressing import get_address_host_port, parse_address

    try:
        scheme, _ = parse_address(address)
        if scheme in ("tcp", "tls", "ws", "wss"):  # the schemes that need a host and a port
            get_address_host_port(address)
    except ValueError as exc:
        raise CampaignError(f"--scheduler {address!r}: not a scheduler address ({exc}); expected "
                            "e.g. tcp://10.0.0.5:8786") from None


def executor(kind: str = "dask", workers: int | None = None, address: str | None = None):
    """The executor by name: 'serial' or 'dask'."""
    if kind == "serial":
        if address is not None:
            raise CampaignError("--scheduler needs the dask executor")
        return SerialExecutor()
    if kind == "dask":
        return DaskExecutor(workers, address)
    raise CampaignError(f"executor = {kind!r}: expected 'serial' or 'dask'")

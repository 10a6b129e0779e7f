"""Where a study's trials run when they outgrow one machine: a Dask cluster.

``--scheduler local[:N]`` starts a Dask ``LocalCluster`` of N single-threaded worker
processes (N defaults to the machine's cores); an address (``tcp://host:8786``, or
``host:8786``) connects to a running scheduler, whose workers have the package installed
(docs/cluster.md). Each trial's simulation is one task; the client (the study's process)
writes the chain cache and the results, so workers share no file system with it. A
worker that dies costs only its running tasks: the scheduler runs them again on another
worker, and each task's result reaches the client once.
"""
from __future__ import annotations

import logging
import os

CONNECT_TIMEOUT = "5s"
# A LocalCluster shares this machine's cores with its own bookkeeping: no statistical
# profiler (it samples every worker's stack every 10 ms), the event loops' watchdog tick
# at 200 ms (default 20 ms) and the memory monitors at 1 s (100 ms). Simulations take
# seconds; a finer watch costs only their time (idle, the cluster's processes used 11 %
# of a core with the defaults, 4 % with these; 2026-12-21)
QUIET_WORKERS = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.tick.interval": "200ms",
                 "distributed.worker.memory.monitor-interval": "1s"}   # a scheduler that does not answer in this time is not there


class SchedulerError(Exception):
    """A scheduler spec that is wrong, or a scheduler that cannot be reached (one line)."""


def parse_scheduler(spec: str) -> tuple[str, int | str]:
    """("local", N) or ("address", "tcp://host:port")."""
    spec = spec.strip()
    if spec == "local" or spec.startswith("local:"):
        n = spec[len("local:"):] if ":" in spec else str(os.cpu_count() or 1)
        if not n.isdigit() or not 1 <= int(n) <= 64:
            raise SchedulerError(f"local:N needs N in 1..64 worker processes, got {spec!r}")
        return "local", int(n)
    address = spec if "://" in spec else f"tcp://{spec}"
    scheme, _, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if scheme not in ("tcp", "tls") or not host or not port.isdigit():
        raise SchedulerError(f"need local, local:N or a scheduler address such as "
                             f"tcp://host:8786, got {spec!r}")
    return "address", address


class DaskRunner:
    """A Dask client (and, for ``local:N``, the cluster it started): ``map(fn, tasks,
    key)`` submits one task per item and yields fn's results as they complete."""

    def __init__(self, spec: str):
        kind, value = parse_scheduler(spec)
        try:
            import dask
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise SchedulerError("Dask is not installed (pip install 'dask[distributed]')") from None
        self.cluster = None
        quiet = logging.ERROR
        try:
            if kind == "local":
                # (the nannies pass this configuration on to the workers they start)
                with dask.config.set(QUIET_WORKERS):
                    self.cluster = LocalCluster(n_workers=value, threads_per_worker=1,
                                                processes=True, dashboard_address=None,
                                                silence_logs=quiet)
                self.client = Client(self.cluster)
            else:
                self.client = Client(value, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as e:
            self.close()
            raise SchedulerError(f"cannot reach the scheduler at {value} "
                                 f"({str(e).splitlines()[0] if str(e) else type(e).__name__})") from None
        self.spec = spec

    def workers(self) -> int:
        return len(self.client.scheduler_info()["workers"])

    def map(self, fn, tasks, key):
        """fn(task) for every task, as they finish (any order); ``key(task)`` names each
        task uniquely, so a result the scheduler ran twice (after a worker died) is still
        one result here."""
        from dask.distributed import as_completed
        futures = [self.client.submit(fn, task, key=key(task), pure=False) for task in tasks]
        try:
            for future in as_completed(futures):
                yield future.result()
                future.release()
        finally:
            for f in futures:
                f.cancel()

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self.cluster is not None:
            self.cluster.close()

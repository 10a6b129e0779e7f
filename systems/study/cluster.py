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

CONNECT_TIMEOUT = "5s"    # a scheduler that does not answer in this time is not there
WORKERS_TIMEOUT = "60s"   # nor is a cluster whose first worker has not joined by then
# A LocalCluster shares this machine's cores with its own bookkeeping: no statistical
# profiler (it samples every worker's stack every 10 ms), the event loops' watchdog tick
# at 200 ms (default 20 ms) and the memory monitors at 1 s (100 ms). Simulations take
# seconds; a finer watch costs only their time (idle, the cluster's processes used 11 %
# of a core with the defaults, 4 % with these; 2026-12-21).
QUIET_WORKERS = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.tick.interval": "200ms",
                 "distributed.worker.memory.monitor-interval": "1s"}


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


def _worker_versions() -> dict:
    """On a worker: what decides the chains it makes."""
    import importlib.metadata

    from esec_drake.study.chain_cache import CHAIN_FORMAT_VERSION
    return {"esec-drake": importlib.metadata.version("esec-drake"),
            "chain format": CHAIN_FORMAT_VERSION, "drake": importlib.metadata.version("drake")}


class DaskRunner:
    """A Dask client (and, for ``local:N``, the cluster it started): ``map(fn, tasks,
    key)`` submits one task per item and yields fn's results as they complete. Made only
    when at least one worker answers with the package and chain format of this process."""

    def __init__(self, spec: str):
        import dask
        from dask.distributed import Client, LocalCluster
        kind, value = parse_scheduler(spec)
        self.cluster = self.client = None
        self.spec = f"local:{value}" if kind == "local" else value
        try:
            if kind == "local":
                # (the nannies pass this configuration on to the workers they start)
                with dask.config.set(QUIET_WORKERS):
                    self.cluster = LocalCluster(n_workers=value, threads_per_worker=1,
                                                processes=True, dashboard_address=None,
                                                silence_logs=logging.ERROR)
                self.client = Client(self.cluster)
            else:
                self.client = Client(value, timeout=CONNECT_TIMEOUT)
            self.client.wait_for_workers(1, timeout=WORKERS_TIMEOUT)
            self._check_workers()
        except (OSError, TimeoutError) as e:
            self.close()
            what = "start a LocalCluster" if kind == "local" else f"reach the scheduler at {value}"
            raise SchedulerError(f"cannot {what} ({_first_line(e)})") from None
        except BaseException:   # a SchedulerError of the checks, Ctrl-C, ...: nothing left
            self.close()
            raise

    def _check_workers(self) -> None:
        """Every worker must make the chains this process would: the same package,
        chain format and Drake (another would fail every task, or worse, not)."""
        mine = _worker_versions()
        try:
            theirs = self.client.run(_worker_versions)
        except Exception as e:   # raised on a worker: the package is not there
            raise SchedulerError(f"a worker of {self.spec} cannot run the study: "
                                 f"{_first_line(e)} (install the package on every worker)") from None
        for worker, versions in theirs.items():
            if versions != mine:
                differ = ", ".join(f"{k} {versions[k]} (here {mine[k]})" for k in mine
                                   if versions.get(k) != mine[k])
                raise SchedulerError(f"worker {worker} has {differ}: install the same "
                                     "package on every worker")

    def map(self, fn, tasks, key):
        """fn(task) for every task, as they finish (any order); ``key(task)`` names each
        task on the scheduler. A task that fails on the cluster's side (a trial that
        killed every worker it ran on) is yielded as ``(task, None, (message,
        traceback))``, as ``fn`` reports its own failures."""
        import traceback

        from dask.distributed import as_completed
        futures = {self.client.submit(fn, task, key=key(task)): task for task in tasks}
        try:
            for future in as_completed(futures):
                try:
                    yield future.result()
                except Exception as e:
                    yield futures[future], None, (f"{type(e).__name__}: {_first_line(e)}",
                                                  traceback.format_exc())
                future.release()
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self) -> None:
        try:
            if self.client is not None:
                self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


def _first_line(e: BaseException) -> str:
    text = str(e)
    return text.splitlines()[0] if text else type(e).__name__

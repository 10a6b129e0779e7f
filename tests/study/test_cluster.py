"""The study on a Dask cluster: the same trials as the process pool's, trial for trial,
and the same again when a worker is killed in the middle of the run."""
import glob
import json
import os
import signal
import threading
import time

import pytest

from esec_drake.cli.study import main
from esec_drake.study.cluster import SchedulerError, parse_scheduler

ACTIONS = "hide,push,take_down"   # 3 actions x 3 variants: 9 simulations
STUDY = ["--perception", "oracle", "--actions", ACTIONS, "--variants", "3", "-q"]


def trials(out) -> list:
    with open(os.path.join(out, "results.json")) as f:
        return json.load(f)["trials"]


@pytest.fixture(scope="module")
def pool_trials(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("pool"))
    assert main(STUDY + ["--out", out, "--jobs", "2"]) == 0
    return trials(out)


def test_a_local_cluster_gives_the_pools_trials(pool_trials, tmp_path):
    out = str(tmp_path / "dask")
    assert main(STUDY + ["--out", out, "--scheduler", "local:2"]) == 0
    assert trials(out) == pool_trials
    with open(os.path.join(out, "results.json")) as f:
        assert {c["runner"] for c in json.load(f)["summary"]["chains"]} == {"local:2"}


def test_a_worker_killed_in_the_middle_costs_only_its_tasks(pool_trials, tmp_path):
    from dask.distributed import Client, LocalCluster
    out = str(tmp_path / "dask")
    cached = os.path.join(out, "chains", "oracle-s0-d0", "*.json")
    killed = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)   # worker address -> process id

        def kill_a_busy_worker_when_the_first_chain_is_in():
            deadline = time.monotonic() + 120
            while not glob.glob(cached) and time.monotonic() < deadline:
                time.sleep(0.02)
            while time.monotonic() < deadline:   # one that is running a trial now
                busy = [w for w, keys in client.processing().items() if keys and w in pids]
                if busy:
                    killed["running"] = list(client.processing()[busy[0]])
                    killed["done_before"] = len(glob.glob(cached))
                    os.kill(pids[busy[0]], signal.SIGKILL)   # as a crash or the OOM killer
                    return
                time.sleep(0.01)
        killer = threading.Thread(target=kill_a_busy_worker_when_the_first_chain_is_in)
        killer.start()
        assert main(STUDY + ["--out", out, "--scheduler", cluster.scheduler_address]) == 0
        killer.join()
    assert killed.get("running"), "the killed worker must have been running a trial"
    assert 1 <= killed["done_before"] < 9, "the worker must die in the middle of the run"
    assert trials(out) == pool_trials          # nothing lost, nothing counted twice
    assert len(glob.glob(cached)) == 9


def test_several_requests_are_one_computation(tmp_path):
    from esec_drake.study.chain_cache import ChainSource
    with ChainSource(str(tmp_path), 1) as source:
        hide, push = source.chains_many([(["hide"], [0], "oracle", 0.0, 0.0),
                                         (["push"], [0, 1], "oracle", 0.0, 0.0)], "both")
    assert list(hide) == ["hide"] and len(hide["hide"]) == 1
    assert list(push) == ["push"] and len(push["push"]) == 2
    assert [log["chains"] for log in source.log] == [1, 2]
    assert source.log[0]["seconds"] > 0 and source.log[1]["seconds"] == 0.0


@pytest.mark.parametrize("spec, expected", [
    ("local:3", ("local", 3)), ("tcp://10.0.0.5:8786", ("address", "tcp://10.0.0.5:8786")),
    ("host.lab:8786", ("address", "tcp://host.lab:8786"))])
def test_scheduler_specs(spec, expected):
    assert parse_scheduler(spec) == expected


@pytest.mark.parametrize("spec", ["local:0", "local:x", "nowhere", "http://h:1", "tcp://h"])
def test_bad_scheduler_specs(spec):
    with pytest.raises(SchedulerError):
        parse_scheduler(spec)


def test_an_unreachable_scheduler_is_one_line_and_exit_2(tmp_path, capsys):
    import socket
    with socket.socket() as s:   # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    status = main(STUDY + ["--out", str(tmp_path), "--scheduler", f"tcp://127.0.0.1:{port}"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "cannot reach the scheduler" in err[0]
    assert not os.path.exists(os.path.join(tmp_path, "chains"))

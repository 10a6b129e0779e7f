"""The human experiment's tests share one set of stimuli (one evaluation variant and the
training variant of every action: 20 stimuli, made once per session) and start real
servers (``python -m esec_drake.cli human-study serve``) on 127.0.0.1."""
from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from esec_drake.human_study.experiment import pool_pairs, training_pairs
from esec_drake.human_study.stimuli import prepare_stimuli
from esec_drake.study.variants import default_actions

URL_LINE = re.compile(r"serving the human experiment at (http://\S+)")


@pytest.fixture(scope="session")
def stimuli_folder(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("human_stimuli"))
    actions = default_actions()   # the human study is of the paper's ten
    prepare_stimuli(folder, training_pairs(actions) + pool_pairs(actions, 1))
    return folder


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ExperimentServer:
    """``serve`` in a subprocess: ``url`` and ``admin_token`` as it printed them."""

    def __init__(self, db: str, stimuli: str, port: int, *options: str):
        self.args = [sys.executable, "-m", "esec_drake.cli", "human-study", "serve", "--db", db,
                     "--stimuli", stimuli, "--port", str(port), *options]
        self.proc = None
        self.env = {k: v for k, v in os.environ.items() if k != "ESEC_ADMIN_TOKEN"}

    def start(self) -> "ExperimentServer":
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env={**self.env, "PYTHONUNBUFFERED": "1"})
        self.url = URL_LINE.search(self.proc.stdout.readline()).group(1)
        self.admin_token = self.proc.stdout.readline().split()[-1]
        deadline = time.monotonic() + 30
        while True:   # the socket listens from the start; wait until the app answers
            try:
                urllib.request.urlopen(self.url, timeout=5).read()
                return self
            except OSError:
                if time.monotonic() > deadline or self.proc.poll() is not None:
                    raise RuntimeError("the server did not come up: " + self.proc.stderr.read())
                time.sleep(0.1)

    def stop(self, crash: bool = False) -> str:
        """Stop it as Ctrl-C would (``crash``: kill it, as a power cut would); its stderr."""
        self.proc.send_signal(9 if crash else 2)
        try:
            _, err = self.proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        return err

    def restarted(self, crash: bool = False) -> "ExperimentServer":
        """Stopped (or killed), and a new one started as it was (the same file, stimuli
        and port) and with its admin token, through $ESEC_ADMIN_TOKEN as a lab would:
        the participants hold it."""
        self.stop(crash)
        again = ExperimentServer.__new__(ExperimentServer)
        again.args, again.proc = list(self.args), None
        again.env = {**self.env, "ESEC_ADMIN_TOKEN": self.admin_token}
        return again.start()

    def admin(self, path: str) -> dict:
        request = urllib.request.Request(self.url.rstrip("/") + path,
                                         headers={"Authorization": f"Bearer {self.admin_token}"})
        with urllib.request.urlopen(request, timeout=30) as r:
            return json.load(r)


@pytest.fixture
def server_factory(stimuli_folder, tmp_path):
    servers = []

    def make(*options, db=None, port=None):
        s = ExperimentServer(db or str(tmp_path / "experiment.sqlite"), stimuli_folder,
                             port if port is not None else free_port(), "--variants", "1",
                             *options)
        servers.append(s)
        return s.start()
    yield make
    for s in servers:
        if s.proc is not None and s.proc.poll() is None:
            s.stop()

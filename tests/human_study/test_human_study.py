"""The human experiment: its file, its rules, its server under load and restarts, the
real page in Chromium, and the analysis."""
from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

from esec_drake.human_study import analysis
from esec_drake.human_study.participants import (
    CHROMIUM,
    Behaviour,
    BrowserParticipant,
    HttpParticipant,
    SimulationError,
    frame_at_or_after,
    request_json,
)
from esec_drake.human_study.store import Conflict, ExperimentStore, StoreError

FRAME = 1.0 / 30.0


# ----------------------------------------------------------------------------- the file

def test_store_takes_only_the_next_answer_and_each_once(tmp_path):
    store = ExperimentStore(str(tmp_path / "e.sqlite"))
    store.configure({"trials": 2, "variants": 1, "seed": 0, "actions": ["hide"]})
    ids = store.sync_stimuli([{"action": "hide", "variant": 0, "training": False,
                               "esec": {"columns": [0.0]}}])
    token = store.new_participant(lambda number: [ids[("hide", 0)]] * 2)
    stimulus = {"id": ids[("hide", 0)], "action": "hide", "variant": 0}
    assert store.record_answer(token, 0, stimulus, False, 1.5, "hide", {}) == (True, 1)
    assert store.record_answer(token, 0, stimulus, False, 1.5, "hide", {}) == (False, 1)
    with pytest.raises(Conflict, match="answered already"):
        store.record_answer(token, 0, stimulus, False, 1.5, "cut", {})
    with pytest.raises(Conflict, match="not the next"):
        store.record_answer(token, 5, stimulus, False, None, "hide", {})
    assert [a["trial_index"] for a in store.answers()] == [0]
    assert store.participant(token)["answered"] == 1


def test_store_refuses_another_experiment_and_other_stimuli(tmp_path):
    path = str(tmp_path / "e.sqlite")
    store = ExperimentStore(path)
    store.configure({"trials": 2, "variants": 1, "seed": 0})
    assert store.configure({"trials": None, "variants": None, "seed": None})["trials"] == 2
    with pytest.raises(StoreError, match="trials 2 .given 3."):
        store.configure({"trials": 3, "variants": None, "seed": None})
    store.sync_stimuli([{"action": "hide", "variant": 0, "training": False, "esec": {"a": 1}}])
    with pytest.raises(StoreError, match="made by other code"):
        store.sync_stimuli([{"action": "hide", "variant": 0, "training": False, "esec": {"a": 2}}])
    other = tmp_path / "not.sqlite"
    other.write_text("not a database at all" * 100)
    with pytest.raises(StoreError, match="not an experiment file"):
        ExperimentStore(str(other))


# ----------------------------------------------------------------------------- analysis

def test_press_column_offset_and_P():
    columns = [0.0, 2.066667, 4.633333, 6.766667, 9.6]
    assert analysis.press_column(columns, 0.0) == 0
    assert analysis.press_column(columns, 6.766666666) == 3   # the same frame, 6 decimals
    assert analysis.press_column(columns, 6.733333) == 2
    assert analysis.press_column(columns, 20.0) == 4
    stimuli = {1: {"esec": {"columns": columns, "t0": 0.0, "tot": 10.0,
                            "prediction": {"action": "hide", "column": 3, "t": 6.766667}}}}
    answers = [{"participant": 1, "trial_index": 10, "stimulus_id": 1, "training": False,
                "action": "hide", "variant": 0, "press_time": t, "chosen": c}
               for t, c in ((6.766667, "hide"), (9.7, "hide"), (2.1, "cut"), (None, "hide"))]
    answers.insert(0, {**answers[0], "training": True})
    records = analysis.trial_records(answers, stimuli)
    assert [r["trial"] for r in records] == [1, 2, 3, 4]          # training not counted
    assert [r["column_offset"] for r in records] == [0, 1, -2, None]
    assert [r["P"] for r in records] == [pytest.approx(32.333, abs=1e-3),
                                         pytest.approx(3.0), None, None]
    assert records[0]["esec_P"] == pytest.approx(32.333, abs=1e-3)
    assert [r["correct"] for r in records] == [True, True, False, True]


def test_frames_and_behaviour():
    assert frame_at_or_after(4.366667, 30.0) == pytest.approx(131 / 30)
    assert frame_at_or_after(4.37, 30.0) == pytest.approx(132 / 30)
    timing = {"action": "hide", "t0": 1.0, "columns": [1.0, 3.0, 9.0], "duration": 9.5,
              "prediction": {"action": "hide", "column": 1, "t": 3.0}}
    exact = Behaviour.draw(np.random.default_rng(0), 0.0, 1.0)
    assert exact.target(timing, training=False) == 3.0
    assert exact.target(timing, training=True) == 1.0
    assert exact.choose("hide", ["hide", "cut"]) == "hide"
    wrong = {**timing, "prediction": {"action": "cut", "column": 1, "t": 3.0}}
    assert exact.target(wrong, training=False) == 9.0   # the ESEC missed: the last event
    slow = Behaviour.draw(np.random.default_rng(1), 0.5, 0.9)
    assert 0.1 < slow.delay < 2.0 and slow.target(timing, False) > 3.0
    late = Behaviour.draw(np.random.default_rng(2), 1.0, 1.0)
    assert late.target(wrong, training=False) is None   # after the end: no press


# ----------------------------------------------------------------------------- the server

def request(url: str, method: str = "GET", body=None, raw: bytes | None = None, headers=None):
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    r = urllib.request.Request(url, data=data, method=method,
                               headers={"Content-Type": "application/json", **(headers or {})})
    try:
        with urllib.request.urlopen(r, timeout=30) as response:
            return response.status, response.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


def test_bad_requests_are_4xx_with_one_line_of_json(server_factory):
    server = server_factory("--trials", "2")
    base = server.url.rstrip("/")
    status, text = request(base + "/api/participants", "POST", {})
    token = json.loads(text)["token"]
    cases = [
        ("GET", "/api/participants/nobody", None, None, 404),
        ("GET", f"/api/participants/{token}/trials/3", None, None, 409),     # not the next
        ("GET", f"/api/participants/{token}/trials/99", None, None, 404),
        ("GET", f"/api/participants/{token}/trials/x", None, None, 422),
        ("POST", "/api/participants", {"age_range": "ancient"}, None, 422),
        ("POST", "/api/participants", {"name": "Ann"}, None, 422),            # no personal data
        ("POST", "/api/participants", None, b"{not json", 422),
        ("POST", f"/api/participants/{token}/trials/0/answer", {"press_time": 1.0}, None, 422),
        ("POST", f"/api/participants/{token}/trials/0/answer",
         {"press_time": 1.0, "chosen": "dance"}, None, 422),
        ("POST", f"/api/participants/{token}/trials/0/answer",
         {"press_time": -1.0, "chosen": "hide"}, None, 422),
        ("POST", f"/api/participants/{token}/trials/0/answer",
         {"press_time": 1e9, "chosen": "hide"}, None, 422),
        ("POST", f"/api/participants/{token}/trials/0/answer", None, b"x" * 20000, 413),
        ("GET", "/api/admin/export", None, None, 401),
        ("GET", "/static/../web_app.py", None, None, 404),      # beside static/: not served
        ("GET", "/static/%2e%2e/web_app.py", None, None, 404),
        ("GET", "/static/%00", None, None, 404),
        ("POST", f"/api/participants/{token}/trials/0/answer",
         None, b'{"press_time": NaN, "chosen": "hide"}', 422),
        ("POST", f"/api/participants/{token}/trials/0/answer",
         None, b'{"press_time": 1.0, "chosen": "hide", "client": {"t": Infinity}}', 422),
        ("GET", "/nothing/here", None, None, 404),
    ]
    for method, path, body, raw, expected in cases:
        status, text = request(base + path, method, body, raw)
        assert status == expected, (method, path, status, text)
        assert "\n" not in text.strip() and "Traceback" not in text, (path, text)
        assert set(json.loads(text)) == {"error"}, (path, text)
    status, text = request(base + "/api/admin/export", headers={"Authorization": "Bearer nope"})
    assert status == 401
    export = server.admin("/api/admin/export")
    assert len(export["participants"]) == 1 and export["answers"] == []
    # a chunked body (no Content-Length) could be any size: refused before it is read
    import http.client
    host, port = base.split("//")[1].split(":")
    conn = http.client.HTTPConnection(host, int(port), timeout=30)
    conn.request("POST", "/api/participants", body=iter([b"{}"]),
                 headers={"Content-Type": "application/json"}, encode_chunked=True)
    reply = conn.getresponse()
    assert reply.status == 411 and set(json.loads(reply.read())) == {"error"}
    conn.close()
    # the page is told nothing that names or numbers the stimulus of a counted trial
    status, text = request(base + f"/api/participants/{token}/trials/0")
    trial = json.loads(text)["trial"]
    assert set(trial) == {"index", "total", "training", "highlight"}
    assert set(json.loads(text)["stimulus"]) == {"camera", "fps", "duration", "objects", "frames"}
    assert "Traceback" not in server.stop()


def test_twenty_participants_at_once_and_a_restart_lose_nothing(server_factory, tmp_path):
    """20 participants through the JSON API, each answering training and three trials;
    the server is killed (no clean shutdown) and started again while they answer. Every answer each one got
    acknowledged is in the file once, in order; nothing else is."""
    server = server_factory("--trials", "3")
    people = [HttpParticipant(server.url, server.admin_token,
                              Behaviour.draw(np.random.default_rng(i), 0.3, 0.9), trials=3,
                              pace=0.05) for i in range(20)]
    errors = []

    def take_part(person):
        try:
            person.run()
        except Exception as e:   # noqa: BLE001 -- reported below, with the others
            errors.append(f"{type(e).__name__}: {e}")

    threads = [threading.Thread(target=take_part, args=(p,)) for p in people]
    for t in threads:
        t.start()
    db = str(tmp_path / "experiment.sqlite")
    deadline = time.monotonic() + 60
    while _answers_in(db) < 80 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _answers_in(db) < 20 * 13, "the restart must come while they answer"
    again = server.restarted(crash=True)
    assert again.admin_token == server.admin_token   # $ESEC_ADMIN_TOKEN kept it
    try:
        for t in threads:
            t.join(timeout=120)
        assert all(not t.is_alive() for t in threads)
        assert errors == []
        rows = again.admin("/api/admin/export")["answers"]
    finally:
        again.stop()
    assert len(rows) == 20 * 13
    by_token = {}
    for r in rows:
        by_token.setdefault(r["token"], []).append(r)
    for p in people:
        mine = by_token[p.token]
        assert [r["trial_index"] for r in mine] == list(range(13))
        assert [(r["chosen"], r["press_time"]) for r in mine] == \
            [(a["chosen"], a["press_time"]) for a in p.answered]
        assert sum(r["training"] for r in mine) == 10


def test_a_reply_cut_off_by_a_dying_server_is_asked_again():
    """The server killed while it writes a reply: the participant asks again (the answer
    was committed or not; the store recognises the same answer twice)."""
    import http.server

    replies = []

    class CutOnce(http.server.BaseHTTPRequestHandler):
        def do_POST(self):   # noqa: N802 -- http.server's name
            self.rfile.read(int(self.headers["Content-Length"]))
            self.send_response(200)
            self.send_header("Content-Length", "37")
            self.end_headers()
            if not replies:           # the first reply stops after its headers
                replies.append("cut")
                self.close_connection = True
                return
            body = b'{"stored": false}'
            replies.append("whole")
            self.wfile.write(body + b" " * (37 - len(body)))

        def log_message(self, *args):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), CutOnce)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        url = f"http://127.0.0.1:{httpd.server_address[1]}/answer"
        assert request_json(url, "POST", {"a": 1}, retry_for=10) == {"stored": False}
        assert replies == ["cut", "whole"]
        replies.clear()
        with pytest.raises(SimulationError, match="no experiment server answers"):
            request_json(url, "POST", {"a": 1})   # no retry window: the cut is the answer
    finally:
        httpd.shutdown()
        httpd.server_close()


def _answers_in(db: str) -> int:
    try:
        with sqlite3.connect(db, timeout=5) as c:
            return c.execute("SELECT COUNT(*) FROM answers").fetchone()[0]
    except sqlite3.Error:
        return 0


@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="Debian's chromium is not installed "
                    "(make system-deps as root, or apt-get install chromium)")
def test_the_page_in_chromium_training_trials_reload_restart_and_analysis(
        server_factory, tmp_path):
    """One participant in headless Chromium: consent, the ten training trials (the page
    reloaded after the fourth), two counted trials with the server restarted between
    them, pressing exactly at the ESEC's moments; then the analysis."""
    server = server_factory("--trials", "2")
    state = {"server": server}

    def restart(answers: int):
        if answers == 11:   # the first counted trial is answered
            state["server"] = state["server"].restarted()
    person = BrowserParticipant(server.url, server.admin_token,
                                Behaviour.draw(np.random.default_rng(0), 0.0, 1.0),
                                reload_after=4, on_answer=restart)
    person.run()
    try:
        rows = state["server"].admin("/api/admin/export")["answers"]
    finally:
        state["server"].stop()
    assert [r["trial_index"] for r in rows] == list(range(12))
    assert [r["training"] for r in rows] == [True] * 10 + [False] * 2
    assert all(r["chosen"] == r["action"] for r in rows)
    # the stimulus's clock: every press is recorded as the frame on the screen at the key
    # event, within a frame (and a display refresh) of the event's own time; the counted
    # trials' presses, made in the page's animation frame, at the first frame at or after
    # the aim
    assert len(person.pressed) == 12
    for p in person.pressed:
        lag = p["elapsed_ms"] / 1000.0 - p["press_time"]
        assert -1e-3 <= lag <= FRAME + 1 / 60 + 0.005, p
    for p in person.pressed[10:]:
        assert -1e-4 <= p["press_time"] - p["target"] <= FRAME + 1e-4, p
    # the analysis: pressed at the ESEC's moments, so in the ESEC's own column (3B's 0)
    out = tmp_path / "analysis"
    done = subprocess.run([sys.executable, "-m", "esec_drake.cli", "human-study", "analyze",
                           str(tmp_path / "experiment.sqlite"), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads((out / "human_study.json").read_text())
    trials = result["trials"]
    assert len(trials) == 2 and all(t["correct"] for t in trials)
    predicted = [t for t in trials if t["esec_P"] is not None]
    assert predicted, "the ESEC predicts the nominal variants: both trials are checked"
    assert [t["column_offset"] for t in predicted] == [0] * len(predicted)
    for t in trials:
        if t["esec_P"] is not None:
            assert t["P"] == pytest.approx(t["esec_P"], abs=0.01)
    for name in analysis.FIGURES.values():
        assert (out / name).stat().st_size > 1000


# ----------------------------------------------------------------------------- commands

@pytest.mark.parametrize("args, message", [
    (["serve", "--db", "X", "--port", "70000"], "--port"),
    (["serve", "--db", "X", "--trials", "0"], "--trials"),
    (["serve", "--db", "X", "--variants", "31"], "--variants"),
    (["serve", "--db", "/proc/nope/e.sqlite"], "--db"),
    (["serve", "--db", "DIR"], "is a directory"),
    (["serve", "--db", "X", "--host", "no.such.host.invalid"], "--host"),
    (["analyze", "NOFILE"], "no such file"),
    (["analyze", "TEXT"], "not an experiment file"),
    (["simulate", "--url", "ftp://x", "--admin-token", "t"], "--url"),
    (["simulate", "--url", "http://127.0.0.1:9/", "--admin-token", "t"], "no experiment server"),
    (["simulate", "--url", "http://127.0.0.1:9/", "--admin-token", "t", "--browsers", "9"],
     "--browsers"),
    (["dance"], "invalid choice"),
])
def test_bad_command_lines_are_one_line_and_exit_2(tmp_path, args, message):
    (tmp_path / "TEXT").write_text("hello\n" * 100)
    (tmp_path / "DIR").mkdir()
    args = [str(tmp_path / a) if a in ("X", "DIR", "NOFILE", "TEXT") else a for a in args]
    done = subprocess.run([sys.executable, "-m", "esec_drake.cli", "human-study", *args],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not (tmp_path / "X").exists()


def test_a_port_in_use_fails_before_any_work(tmp_path):
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        done = subprocess.run([sys.executable, "-m", "esec_drake.cli", "human-study", "serve",
                               "--db", str(tmp_path / "e.sqlite"), "--port", str(port),
                               "--stimuli", str(tmp_path / "stimuli")],
                              capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "cannot listen" in done.stderr
    assert not (tmp_path / "stimuli").exists()


def test_a_short_admin_token_from_the_environment_is_refused(tmp_path):
    done = subprocess.run([sys.executable, "-m", "esec_drake.cli", "human-study", "serve",
                           "--db", str(tmp_path / "e.sqlite"), "--port", "0",
                           "--stimuli", str(tmp_path / "stimuli")],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "ESEC_ADMIN_TOKEN": "short"})
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and "ESEC_ADMIN_TOKEN" in lines[0]
    assert not (tmp_path / "e.sqlite").exists() and not (tmp_path / "stimuli").exists()

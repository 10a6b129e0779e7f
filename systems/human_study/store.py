"""The experiment's SQLite file: its configuration, its stimuli, its participants and
every answer, each committed before the next trial is served.

One file holds everything the analysis needs (``analyze`` reads nothing else): the
stimuli table keeps each stimulus's ESEC summary (column times, t0, tot, the ESEC's
prediction), so the figures are drawn from what the participants were shown even if the
code's chains change later. Participants are a random token and an optional age range
and handedness, nothing else.

Writes are serialised by SQLite (``BEGIN IMMEDIATE``; WAL, so that readers never wait):
an answer is taken only for the participant's next trial, and the same answer sent again
(a retry after a lost response, a reload) is recognised and not stored twice.
"""
from __future__ import annotations

import json
import os
import secrets
import sqlite3
import time
import urllib.parse
from contextlib import contextmanager

SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS stimuli (
    id INTEGER PRIMARY KEY, action TEXT NOT NULL, variant INTEGER NOT NULL,
    training INTEGER NOT NULL, esec TEXT NOT NULL, UNIQUE (action, variant));
CREATE TABLE IF NOT EXISTS participants (
    number INTEGER PRIMARY KEY, token TEXT NOT NULL UNIQUE,
    created REAL NOT NULL, age_range TEXT, handedness TEXT, plan TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS answers (
    token TEXT NOT NULL REFERENCES participants (token), trial_index INTEGER NOT NULL,
    stimulus_id INTEGER NOT NULL REFERENCES stimuli (id), training INTEGER NOT NULL,
    action TEXT NOT NULL, variant INTEGER NOT NULL, press_time REAL, chosen TEXT NOT NULL,
    client TEXT NOT NULL, received REAL NOT NULL, PRIMARY KEY (token, trial_index));
CREATE TABLE IF NOT EXISTS servings (
    token TEXT NOT NULL, trial_index INTEGER NOT NULL, served REAL NOT NULL);
"""


class StoreError(Exception):
    """The file is not an experiment of this kind, or not this experiment (one line)."""


class Conflict(Exception):
    """An answer that cannot be taken: not the participant's next trial, or a different
    answer to a trial already answered."""


class ExperimentStore:
    """The experiment file ``path``, made if new; ``read_only`` (the analysis) never
    writes to it, not even the schema."""

    def __init__(self, path: str, read_only: bool = False):
        self.path, self.read_only = path, read_only
        try:
            if read_only:
                with self._connect() as db:
                    found = db.execute("SELECT value FROM meta WHERE key='schema'").fetchone()
                if found is None or found[0] != str(SCHEMA_VERSION):
                    raise StoreError(f"{path}: not an experiment file of schema {SCHEMA_VERSION}")
                return
            with self._connect() as db:
                db.execute("PRAGMA journal_mode=WAL")
                db.executescript(_SCHEMA)
                found = db.execute("SELECT value FROM meta WHERE key='schema'").fetchone()
                if found is None:
                    db.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
                elif found[0] != str(SCHEMA_VERSION):
                    raise StoreError(f"{path}: an experiment file of schema {found[0]}, "
                                     f"this code reads {SCHEMA_VERSION}")
        except sqlite3.DatabaseError as e:
            raise StoreError(f"{path}: not an experiment file ({e})") from None

    @contextmanager
    def _connect(self, write: bool = False):
        if self.read_only:
            uri = "file:" + urllib.parse.quote(os.path.abspath(self.path)) + "?mode=ro"
            db = sqlite3.connect(uri, uri=True, timeout=30.0, isolation_level=None)
        else:
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            db.execute("PRAGMA foreign_keys=ON")
            if write:
                db.execute("BEGIN IMMEDIATE")
            yield db
            if write:
                db.execute("COMMIT")
        except BaseException:
            if write and db.in_transaction:
                db.execute("ROLLBACK")
            raise
        finally:
            db.close()

    # ------------------------------------------------------------------ set-up
    def configure(self, config: dict) -> dict:
        """Store ``config`` (the experiment's options) if the file is new; otherwise
        return the stored one, after checking the given values (None: not given) agree."""
        with self._connect(write=True) as db:
            row = db.execute("SELECT value FROM meta WHERE key='config'").fetchone()
            if row is None:
                missing = [k for k, v in config.items() if v is None]
                if missing:
                    raise ValueError(f"configure: no value for {', '.join(missing)}")
                db.execute("INSERT INTO meta VALUES ('config', ?)", (json.dumps(config),))
                return dict(config)
        stored = json.loads(row[0])
        differ = [f"{k} {stored.get(k)!r} (given {v!r})" for k, v in config.items()
                  if v is not None and stored.get(k) != v]
        if differ:
            raise StoreError(f"{self.path}: this experiment was started with "
                             f"{', '.join(differ)}; start it as it was, or use a new file")
        return stored

    def sync_stimuli(self, stimuli: list[dict]) -> dict:
        """Add ``stimuli`` (action, variant, training, esec) that are new; a stimulus the
        file has with another ESEC summary is an error (its answers would be analysed
        against chains they were not shown with). Returns {(action, variant): id}."""
        ids = {}
        with self._connect(write=True) as db:
            for s in stimuli:
                esec = json.dumps(s["esec"], sort_keys=True)
                row = db.execute("SELECT id, esec FROM stimuli WHERE action=? AND variant=?",
                                 (s["action"], s["variant"])).fetchone()
                if row is None:
                    cur = db.execute("INSERT INTO stimuli (action, variant, training, esec) "
                                     "VALUES (?, ?, ?, ?)",
                                     (s["action"], s["variant"], int(s["training"]), esec))
                    ids[(s["action"], s["variant"])] = cur.lastrowid
                elif row[1] != esec:
                    raise StoreError(f"{self.path}: its stimulus {s['action']} variant "
                                     f"{s['variant']} was made by other code (another chain "
                                     "or library); use a new file for this code")
                else:
                    ids[(s["action"], s["variant"])] = row[0]
        return ids

    # ------------------------------------------------------------------ participants
    def new_participant(self, plan_of, age_range: str | None = None,
                        handedness: str | None = None) -> str:
        """A new participant, numbered 1, 2, ... in the order they join, with the trial
        plan ``plan_of(number)``; returns their token."""
        token = secrets.token_urlsafe(12)
        with self._connect(write=True) as db:
            number = db.execute("SELECT COALESCE(MAX(number), 0) + 1 FROM participants"
                                ).fetchone()[0]
            db.execute("INSERT INTO participants VALUES (?, ?, ?, ?, ?, ?)",
                       (number, token, time.time(), age_range, handedness,
                        json.dumps(plan_of(number))))
        return token

    def participant(self, token: str) -> dict | None:
        """{number, plan, answered} of ``token``, None if there is no such participant."""
        with self._connect() as db:
            row = db.execute("SELECT number, plan FROM participants WHERE token=?",
                             (token,)).fetchone()
            if row is None:
                return None
            answered = db.execute("SELECT COUNT(*) FROM answers WHERE token=?",
                                  (token,)).fetchone()[0]
        return {"number": row[0], "plan": json.loads(row[1]), "answered": answered}

    def record_answer(self, token: str, index: int, stimulus: dict, training: bool,
                      press_time: float | None, chosen: str, client: dict) -> tuple[bool, int]:
        """Store the answer to trial ``index`` of ``token``; (stored, next index). The same
        answer again is (False, next); anything else but the next trial is a Conflict."""
        with self._connect(write=True) as db:
            answered = db.execute("SELECT COUNT(*) FROM answers WHERE token=?",
                                  (token,)).fetchone()[0]
            if index < answered:
                row = db.execute("SELECT press_time, chosen FROM answers WHERE token=? AND "
                                 "trial_index=?", (token, index)).fetchone()
                if row is not None and row[0] == press_time and row[1] == chosen:
                    return False, answered
                raise Conflict(f"trial {index} was answered already, differently")
            if index > answered:
                raise Conflict(f"trial {index} is not the next one (that is {answered})")
            db.execute("INSERT INTO answers VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                       (token, index, stimulus["id"], int(training), stimulus["action"],
                        stimulus["variant"], press_time, chosen,
                        json.dumps(client, sort_keys=True, allow_nan=False), time.time()))
            return True, answered + 1

    def record_serving(self, token: str, index: int) -> None:
        """Trial ``index`` was sent to ``token``'s browser (again, after a reload): an
        answer after a second serving comes from a participant who saw the start before."""
        with self._connect(write=True) as db:
            db.execute("INSERT INTO servings VALUES (?, ?, ?)", (token, index, time.time()))

    # ------------------------------------------------------------------ reading
    def counts(self) -> dict:
        with self._connect() as db:
            return {"participants": db.execute("SELECT COUNT(*) FROM participants").fetchone()[0],
                    "answers": db.execute("SELECT COUNT(*) FROM answers").fetchone()[0]}

    def config(self) -> dict | None:
        with self._connect() as db:
            row = db.execute("SELECT value FROM meta WHERE key='config'").fetchone()
        return None if row is None else json.loads(row[0])

    def stimuli(self) -> dict[int, dict]:
        with self._connect() as db:
            rows = db.execute("SELECT id, action, variant, training, esec FROM stimuli").fetchall()
        return {r[0]: {"id": r[0], "action": r[1], "variant": r[2], "training": bool(r[3]),
                       "esec": json.loads(r[4])} for r in rows}

    def participants(self) -> list[dict]:
        with self._connect() as db:
            rows = db.execute("SELECT number, token, created, age_range, handedness, plan "
                              "FROM participants ORDER BY number").fetchall()
        return [{"number": r[0], "token": r[1], "created": r[2], "age_range": r[3],
                 "handedness": r[4], "trials": len(json.loads(r[5]))} for r in rows]

    def answers(self) -> list[dict]:
        with self._connect() as db:
            rows = db.execute("SELECT a.token, p.number, a.trial_index, a.stimulus_id, "
                              "a.training, a.action, a.variant, a.press_time, a.chosen, "
                              "a.client, a.received, (SELECT COUNT(*) FROM servings s WHERE "
                              "s.token = a.token AND s.trial_index = a.trial_index) "
                              "FROM answers a JOIN participants p USING (token) "
                              "ORDER BY p.number, a.trial_index").fetchall()
        return [{"token": r[0], "participant": r[1], "trial_index": r[2], "stimulus_id": r[3],
                 "training": bool(r[4]), "action": r[5], "variant": r[6], "press_time": r[7],
                 "chosen": r[8], "client": json.loads(r[9]), "received": r[10],
                 "served": r[11]} for r in rows]

"""The experiment's rules, apart from the web: who sees which stimulus in which order,
what a trial sends the browser, which answers are taken.

Each participant gets the training trials first (one per action, a variant the study
never evaluates, in a random order; the answer panel shows the action) and then
``trials`` of the pool (the study's evaluation variants, ``variants`` per action: all
300 by default) in a random order of their own, drawn from the experiment's seed and the
participant's number, and kept in the file, so that a restart changes nobody's order.
"""
from __future__ import annotations

import json
import math

import numpy as np

from esec_drake.human_study.stimuli import TRAINING_VARIANT_INDEX, prepare_stimuli
from esec_drake.human_study.store import Conflict, ExperimentStore

AGE_RANGES = ("18-24", "25-34", "35-44", "45-54", "55-64", "65+")
HANDEDNESS = ("left", "right", "both")


class NotFound(Exception):
    """No such participant or trial."""


class ConfigError(ValueError):
    """Options that do not make an experiment (one line, naming the option)."""


def pool_pairs(actions, variants: int) -> list[tuple[str, int]]:
    from esec_drake.study.variants import eval_variants
    return [(a, v) for a in actions for v in eval_variants(0, variants)]


def training_pairs(actions) -> list[tuple[str, int]]:
    from esec_drake.study.variants import train_variants
    variant = train_variants(0, TRAINING_VARIANT_INDEX + 1)[TRAINING_VARIANT_INDEX]
    return [(a, variant) for a in actions]


class Experiment:
    """An experiment file and its stimuli, ready to serve. ``config`` holds ``trials``,
    ``variants`` and ``seed`` (None: as the file has them, or the defaults for a new
    file)."""

    def __init__(self, db_path: str, stimuli_folder: str, trials: int | None = None,
                 variants: int | None = None, seed: int | None = None, jobs: int = 2):
        from esec_drake.study.variants import default_actions
        self.store = ExperimentStore(db_path)
        stored = self.store.config()
        if stored is None:   # a new file: the defaults for what was not given
            actions = default_actions()   # the paper's ten, as its human study
            variants = 30 if variants is None else variants
            config = {"variants": variants,
                      "trials": variants * len(actions) if trials is None else trials,
                      "seed": 0 if seed is None else seed, "actions": actions}
            pool = config["variants"] * len(actions)
            if config["trials"] > pool:   # checked before the file keeps it
                raise ConfigError(f"--trials: at most {pool} (the pool: {len(actions)} "
                                  f"actions x {variants} variants), got {trials}")
        else:
            config = {"variants": variants, "trials": trials, "seed": seed}
        self.config = self.store.configure(config)
        self.actions = list(self.config["actions"])
        training = training_pairs(self.actions)
        pool = pool_pairs(self.actions, self.config["variants"])
        self.stimuli = prepare_stimuli(stimuli_folder, training + pool, jobs)
        ids = self.store.sync_stimuli(
            [{"action": a, "variant": v, "training": (a, v) in training,
              "esec": self.stimuli[(a, v)]["esec"]} for a, v in training + pool])
        self.by_id = {ids[p]: {"id": ids[p], "action": p[0], "variant": p[1]}
                      for p in training + pool}
        self.training_ids = [ids[p] for p in training]
        self.pool_ids = [ids[p] for p in pool]
        # what the browser gets: no action name, no chain (the participant must not be
        # able to read the answer off the page); serialised once
        self.payloads = {ids[p]: json.dumps({k: self.stimuli[p][k] for k in
                                             ("camera", "fps", "duration", "objects", "frames")},
                                            separators=(",", ":"))
                         for p in training + pool}

    # ------------------------------------------------------------------ participants
    def plan(self, number: int) -> list[int]:
        rng = np.random.default_rng([self.config["seed"], number])
        training = [self.training_ids[i] for i in rng.permutation(len(self.training_ids))]
        trials = [self.pool_ids[i] for i in rng.permutation(len(self.pool_ids))]
        return training + trials[:self.config["trials"]]

    def join(self, age_range: str | None = None, handedness: str | None = None) -> str:
        if age_range is not None and age_range not in AGE_RANGES:
            raise ValueError(f"age_range: one of {', '.join(AGE_RANGES)} or none")
        if handedness is not None and handedness not in HANDEDNESS:
            raise ValueError(f"handedness: one of {', '.join(HANDEDNESS)} or none")
        return self.store.new_participant(self.plan, age_range, handedness)

    def status(self, token: str) -> dict:
        p = self.store.participant(token)
        if p is None:
            raise NotFound("no such participant")
        return {"next": p["answered"], "total": len(p["plan"]),
                "training": len(self.training_ids), "done": p["answered"] >= len(p["plan"]),
                "actions": self.actions}

    def _trial_of(self, token: str, index: int) -> tuple[dict, dict]:
        """(participant, stimulus) of ``token``'s trial ``index``; NotFound if either is
        not there."""
        p = self.store.participant(token)
        if p is None:
            raise NotFound("no such participant")
        if not 0 <= index < len(p["plan"]):
            raise NotFound(f"no trial {index} (trials 0..{len(p['plan']) - 1})")
        return p, self.by_id[p["plan"][index]]

    def trial(self, token: str, index: int) -> tuple[dict, str]:
        """(trial header, stimulus JSON) of trial ``index``: only the next one is served."""
        p, stimulus = self._trial_of(token, index)
        if index != p["answered"]:
            raise Conflict(f"trial {index} is not the next one (that is {p['answered']})")
        training = index < len(self.training_ids)
        # nothing in it names or numbers the stimulus: the page must not be able to tell
        # the action (the training trials' highlight is the one answer it is given)
        header = {"index": index, "total": len(p["plan"]), "training": training,
                  "highlight": stimulus["action"] if training else None}
        self.store.record_serving(token, index)
        return header, self.payloads[stimulus["id"]]

    def answer(self, token: str, index: int, press_time: float | None, chosen: str,
               client: dict) -> dict:
        p, stimulus = self._trial_of(token, index)
        if chosen not in self.actions:
            raise ValueError(f"chosen: one of {', '.join(self.actions)}")
        duration = self.stimuli[(stimulus["action"], stimulus["variant"])]["duration"]
        if press_time is not None and not (math.isfinite(press_time)
                                           and 0.0 <= press_time <= duration + 1.0):
            raise ValueError(f"press_time: seconds on the stimulus's clock, 0..{duration + 1:.2f}"
                             " (its end and a second's slack), or null for no press")
        stored, following = self.store.record_answer(
            token, index, stimulus, index < len(self.training_ids), press_time, chosen, client)
        return {"stored": stored, "next": following, "done": following >= len(p["plan"])}

    def esec_plan(self, token: str) -> list[dict]:
        """What simulated participants need to press at the ESEC's moments: per trial of
        ``token``'s plan, its stimulus's action, duration and ESEC summary (the admin
        endpoint's answer; never the participant's)."""
        p = self.store.participant(token)
        if p is None:
            raise NotFound("no such participant")
        out = []
        for stimulus_id in p["plan"]:
            s = self.by_id[stimulus_id]
            data = self.stimuli[(s["action"], s["variant"])]
            out.append({"action": s["action"], "variant": s["variant"],
                        "duration": data["duration"], **data["esec"]})
        return out

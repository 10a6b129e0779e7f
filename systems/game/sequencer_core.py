"""The two-agent game's bookkeeping, one update at a time (docs/design.md section
"Robot cell", the game; no Drake here).

Two agents alternate through a sequence of actions: step k is done by ``agents[k % 2]``.
Step 0 starts at the Sequencer's ``start_time``. The agent of step k+1 (the observer of
step k) starts it when it has *recognised* step k, and never before its own previous
action, step k-1, has ended. This is the one timing rule of ``esec_drake.game.timing``,

    start[k+1] = max(start[k] + trigger[k], end[k-1])        (timing.next_start)

read online: at each update (sim time t) the Sequencer records what it sees for the first
time (a step's end, a step's first prediction) and starts the next step at the first
update where both its operands are known. ``trigger[k]`` is how long after its start
step k was recognised:

* mode "esec" / "sec": the first update at which the Predictor watching step k outputs a
  prediction (``Prediction.action is not None``; ``predicted_at``, the sim time the
  observer acted on it) -- or step k's end, if that came first or it is never predicted
  (timing clips the trigger to the duration: a prediction after the end is no
  prediction);
* mode "none": step k's end (its robot reports "done" for that step's command).

Because every operand is the sim time of an update at which it was first seen, and the
frontier step is examined at every update, the update that starts step k+1 is exactly
``next_start(start[k], trigger[k], end[k-1])``; ``advance`` computes the start with
timing's function and checks that.

A prediction naming another action than step k's is a recognition error: it is recorded
and the game goes on with the sequence's next action. A robot status belongs to a step
only if its ``serial`` equals the serial the Sequencer gave that step's command (step k
gets serial k + 1); other statuses are stale and ignored. A "failed" status for a running
step stops the game: the failure is recorded and no further step is started. The game is
finished when every step has ended (timing.completion_time: the last action *to
end*, normally the last in order); ``completion_time`` is that end.

Times are the sim times of the Sequencer's updates (its clock is quantised by its update
rate: an end is when the Sequencer saw "done", not the robot's own planned end).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

from esec_drake.game.timing import next_start
from esec_drake.port_values import SharedWhenCopied
from esec_drake.robot.commands import DONE, FAILED, ActionTargets, RobotCommand, RobotStatus

MODES = ("none", "sec", "esec")
TIME_EPS = 1e-9  # seconds: sim-time comparisons (periodic update times carry rounding)


@dataclass(frozen=True)
class SequenceStep:
    """One action of the game: what, by whom, on which objects."""

    action: str
    agent: str
    targets: ActionTargets = field(default_factory=ActionTargets)


@dataclass(frozen=True)
class RecognitionError:
    """The observer predicted ``predicted`` for step ``step`` (``action``) at sim time t."""

    step: int
    action: str
    predicted: str
    t: float

    def to_json(self) -> dict:
        return {"step": self.step, "action": self.action, "predicted": self.predicted,
                "t": _round(self.t)}


@dataclass(frozen=True)
class Failure:
    """Step ``step`` (``action``) failed: the robot's ``reason``, seen at sim time t."""

    step: int
    action: str
    reason: str
    t: float

    def to_json(self) -> dict:
        return {"step": self.step, "action": self.action, "reason": self.reason,
                "t": _round(self.t)}


@dataclass(frozen=True)
class SequencerState(SharedWhenCopied):
    """The game so far; every tuple has one entry per step.

    Attributes:
        start, end: sim times (s) the step's command was issued / its robot was seen
            "done"; None before.
        predicted: the action the observer's Predictor named for the step (None: not
            predicted, or only after the step had ended; always None in mode "none").
        predicted_at: the sim time (s) the observer acted on that prediction.
        serials: the serial of the step's RobotCommand (0 before it was issued).
        recognition_errors: every prediction that named another action, in order.
        failure: None, or the step whose robot reported "failed".
        finished: every step has ended.
        completion_time: when the last step to end ended (None until finished).
    """

    start: tuple[float | None, ...]
    end: tuple[float | None, ...]
    predicted: tuple[str | None, ...]
    predicted_at: tuple[float | None, ...]
    serials: tuple[int, ...]
    recognition_errors: tuple[RecognitionError, ...] = ()
    failure: Failure | None = None
    finished: bool = False
    completion_time: float | None = None

    @property
    def stopped(self) -> bool:
        """Nothing more will happen: finished or failed."""
        return self.finished or self.failure is not None


def _round(t):
    return None if t is None else round(float(t), 6)


# ----------------------------------------------------------------------------- set-up

def check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    return mode


def check_agents(agents) -> tuple[str, str]:
    agents = tuple(agents)
    if len(agents) != 2 or agents[0] == agents[1] or not all(
            isinstance(a, str) and a for a in agents):
        raise ValueError(f"agents must be two distinct non-empty names, got {agents!r}")
    return agents


def check_steps(steps, agents) -> tuple[SequenceStep, ...]:
    """The steps as a tuple; raises ValueError unless non-empty SequenceSteps with named
    actions, step k by ``agents[k % 2]``."""
    agents = check_agents(agents)
    steps = tuple(steps)
    if not steps:
        raise ValueError("the sequence needs at least one step")
    for k, step in enumerate(steps):
        if not isinstance(step, SequenceStep):
            raise ValueError(f"step {k}: expected a SequenceStep, got {step!r}")
        if not step.action:
            raise ValueError(f"step {k}: no action")
        if step.agent != agents[k % 2]:
            raise ValueError(f"step {k} ({step.action}) is by {step.agent!r}; the agents "
                             f"alternate, so it must be by {agents[k % 2]!r}")
    return steps


def serial_of(k: int) -> int:
    """The serial of step k's command (new for every step, so new for its agent)."""
    return k + 1


def initial_state(n_steps: int) -> SequencerState:
    none = (None,) * n_steps
    return SequencerState(none, none, none, none, (0,) * n_steps)


# ----------------------------------------------------------------------------- the rule

def _getter(source):
    return source if callable(source) else source.__getitem__


def _set(values: tuple, k: int, value) -> tuple:
    return values[:k] + (value,) + values[k + 1:]


def advance(steps: Sequence[SequenceStep], mode: str, state: SequencerState, t: float,
            start_time: float,
            statuses: Mapping[str, RobotStatus] | Callable[[str], RobotStatus],
            predictions: Sequence | Mapping | Callable | None = None) -> SequencerState:
    """The state after the update at sim time ``t``.

    ``statuses`` gives each agent's RobotStatus (by agent name), ``predictions`` the
    Prediction of the Predictor watching step k (by step index; unused in mode "none").
    Either may be a callable; it is asked only for the running steps (their agents /
    their predictions). Returns ``state`` itself when nothing changed.
    """
    if state.stopped:
        return state
    status_of = _getter(statuses)
    prediction_of = _getter(predictions) if mode != "none" else None
    n = len(steps)
    start, end = state.start, state.end
    predicted, predicted_at = state.predicted, state.predicted_at
    errors = state.recognition_errors

    # 1. what the running steps' robots and observers report (steps started before now)
    for k in range(n):
        if start[k] is None or end[k] is not None:
            continue
        step = steps[k]
        status = status_of(step.agent)
        if status.serial == state.serials[k]:  # else stale: an earlier command's status
            if status.state == FAILED:
                failure = Failure(k, step.action, status.reason, float(t))
                return replace(state, start=start, end=end, predicted=predicted,
                               predicted_at=predicted_at, recognition_errors=errors,
                               failure=failure)
            if status.state == DONE:
                end = _set(end, k, float(t))
        if prediction_of is not None and predicted_at[k] is None:
            prediction = prediction_of(k)
            if prediction.action is not None:
                # seen in the update that also sees the end: still in time (trigger = end)
                predicted = _set(predicted, k, prediction.action)
                predicted_at = _set(predicted_at, k, float(t))
                if prediction.action != step.action:
                    errors = errors + (RecognitionError(k, step.action, prediction.action,
                                                        float(t)),)

    # 2. the frontier: start step 0 at start_time, step j when step j-1 is recognised
    #    and the observer's own previous step j-2 has ended
    frontier = next((j for j in range(n) if start[j] is None), None)
    serials = state.serials
    if frontier is not None:
        j = frontier
        if j == 0:
            ready = t >= start_time - TIME_EPS
        else:
            recognised = end[j - 1] is not None or predicted_at[j - 1] is not None
            free = j < 2 or end[j - 2] is not None
            ready = recognised and free
        if ready:
            if j > 0:
                trigger = min(x for x in (predicted_at[j - 1], end[j - 1]) if x is not None)
                own_previous_end = end[j - 2] if j >= 2 else start_time
                rule = float(next_start(start[j - 1], trigger - start[j - 1],
                                        own_previous_end))
                # both operands were first seen at updates up to now, one of them now
                assert abs(rule - t) <= TIME_EPS, (j, rule, t)
            start = _set(start, j, float(t))
            serials = _set(serials, j, serial_of(j))

    finished = all(e is not None for e in end)
    completion = max(end) if finished else None
    new = SequencerState(start, end, predicted, predicted_at, serials, errors, None,
                         finished, completion)
    return state if new == state else new


# ----------------------------------------------------------------------------- outputs

def command(steps: Sequence[SequenceStep], state: SequencerState, agent: str) -> RobotCommand:
    """The agent's command: its latest issued step (RobotCommand() before its first)."""
    for k in range(len(steps) - 1, -1, -1):
        if steps[k].agent == agent and state.serials[k]:
            return RobotCommand(state.serials[k], steps[k].action, steps[k].targets)
    return RobotCommand()


def windows(state: SequencerState) -> tuple[tuple[float | None, float | None], ...]:
    """(start, end) per step, None where not started / not ended: the span of camera
    frames the Predictor watching that step sees."""
    return tuple(zip(state.start, state.end))


@dataclass(frozen=True)
class SequencerReport(SharedWhenCopied):
    """The game's outcome so far: the steps, the mode and the SequencerState."""

    steps: tuple[SequenceStep, ...]
    mode: str
    state: SequencerState

    @property
    def finished(self) -> bool:
        return self.state.finished

    @property
    def failure(self) -> Failure | None:
        return self.state.failure

    def to_json(self) -> dict:
        s = self.state
        return {
            "mode": self.mode,
            "actions": [
                {"name": step.action, "agent": step.agent, "start": _round(s.start[k]),
                 "end": _round(s.end[k]), "predicted": s.predicted[k],
                 "predicted_at": _round(s.predicted_at[k])}
                for k, step in enumerate(self.steps)
            ],
            "recognition_errors": [e.to_json() for e in s.recognition_errors],
            "failure": None if s.failure is None else s.failure.to_json(),
            "completion_time": _round(s.completion_time),
            "finished": s.finished,
        }

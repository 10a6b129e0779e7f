"""The two-agent game's Sequencer (esec_drake.game.sequencer_core and .sequencer).

Fake robots and fake predictors stand in for the robot cell: both read the Sequencer's
``windows`` output (when their step started) and the time, so a robot reports "done"
exactly ``duration`` after its command was issued and a predictor names its action
``trigger`` after its step started. Durations and triggers are multiples of the update
period (0.1 s), so the Sequencer's timeline is timing.schedule's, shifted by the
start time.
"""
from __future__ import annotations

import numpy as np
import pytest
from pydrake.all import AbstractValue, DiagramBuilder, LeafSystem, Simulator

from esec_drake.game import sequencer_core as sc
from esec_drake.game.sequencer import Sequencer
from esec_drake.game.sequencer_core import SequenceStep
from esec_drake.game.timing import completion_time, schedule
from esec_drake.prediction.predictor_core import Prediction
from esec_drake.robot.commands import (
    DONE,
    FAILED,
    RUNNING,
    ActionTargets,
    RobotCommand,
    RobotStatus,
)

ACTIONS = ("take_down", "hide", "shake", "push", "put_on_top")
AGENTS = ("left", "right")
RATE, T0, EPS = 10.0, 0.5, 1e-9


def steps_of(actions, agents=AGENTS, targets=None) -> tuple[SequenceStep, ...]:
    """The steps of ``actions`` as the game builds them (esec_drake.diagrams.robot_game):
    step k by ``agents[k % 2]``, with the action's targets (default none)."""
    targets = targets or {}
    return tuple(SequenceStep(action, agents[k % 2], targets.get(action, ActionTargets()))
                 for k, action in enumerate(actions))


def trigger(s: sc.SequencerState, k: int) -> float | None:
    """When (s after its start) step k was recognised, by the recorded state: timing's
    ``trigger[k]`` (the prediction moment, or the end when that came first)."""
    if s.start[k] is None:
        return None
    moments = [t for t in (s.predicted_at[k], s.end[k]) if t is not None]
    return min(moments) - s.start[k] if moments else None


STEPS = steps_of(ACTIONS, AGENTS, {"hide": ActionTargets("box_a", onto="block_1")})


class FakeRobot(LeafSystem):
    """Status of the command's step: running, "done" ``durations[k]`` after the step's
    window opened, or "failed" ``fail[k][0]`` after it (reason ``fail[k][1]``)."""

    def __init__(self, durations, fail=None):
        super().__init__()
        self._d, self._fail = list(durations), dict(fail or {})
        self.DeclareAbstractInputPort("command", AbstractValue.Make(RobotCommand()))
        self.DeclareAbstractInputPort("windows", AbstractValue.Make(()))
        self.DeclareAbstractOutputPort("status", lambda: AbstractValue.Make(RobotStatus()),
                                       self._Calc)

    def _Calc(self, context, output):
        cmd = self.get_input_port(0).Eval(context)
        if cmd.serial == 0:
            output.set_value(RobotStatus())
            return
        k, t = cmd.serial - 1, context.get_time()
        start = self.get_input_port(1).Eval(context)[k][0]
        state, reason = RUNNING, ""
        if k in self._fail and t >= start + self._fail[k][0] - EPS:
            state, reason = FAILED, self._fail[k][1]
        elif t >= start + self._d[k] - EPS:
            state = DONE
        output.set_value(RobotStatus(cmd.serial, state, cmd.action, start=start,
                                     end=start + self._d[k], reason=reason))


class FakePredictor(LeafSystem):
    """Names ``label`` from ``trigger`` after step k's window opened (None: never)."""

    def __init__(self, k, trigger, label):
        super().__init__()
        self._k, self._trigger, self._label = k, trigger, label
        self.DeclareAbstractInputPort("windows", AbstractValue.Make(()))
        self.DeclareAbstractOutputPort("prediction", lambda: AbstractValue.Make(Prediction()),
                                       self._Calc)

    def _Calc(self, context, output):
        start = self.get_input_port(0).Eval(context)[self._k][0]
        if (self._trigger is None or start is None
                or context.get_time() < start + self._trigger - EPS):
            output.set_value(Prediction())
        else:
            output.set_value(Prediction(action=self._label, column=3, t=start))


def run_game(mode, durations, triggers=None, labels=None, fail=None, until=None,
             steps=STEPS):
    """Sequencer + two fake robots (+ one fake predictor per step unless mode "none");
    simulated to ``until`` (default: 1 s after the no-prediction completion)."""
    builder = DiagramBuilder()
    seq = builder.AddSystem(Sequencer(steps, mode, AGENTS, start_time=T0, update_rate=RATE))
    for agent in AGENTS:
        robot = builder.AddSystem(FakeRobot(durations, fail))
        builder.Connect(seq.GetOutputPort(f"{agent}_command"), robot.get_input_port(0))
        builder.Connect(seq.GetOutputPort("windows"), robot.get_input_port(1))
        builder.Connect(robot.get_output_port(0), seq.GetInputPort(f"{agent}_status"))
    if mode != "none":  # in mode "none" the prediction ports stay unconnected
        for k, step in enumerate(steps):
            label = (labels or {}).get(k, step.action)
            p = builder.AddSystem(FakePredictor(k, triggers[k], label))
            builder.Connect(seq.GetOutputPort("windows"), p.get_input_port(0))
            builder.Connect(p.get_output_port(0), seq.GetInputPort(f"prediction_{k}"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(until if until is not None else T0 + sum(durations) + 1.0)
    context = seq.GetMyContextFromRoot(simulator.get_context())
    return seq, context


def starts_ends(state):
    return np.array(state.start, dtype=float), np.array(state.end, dtype=float)


# --- the game in closed loop ---------------------------------------------------------

def test_mode_none_each_step_starts_at_the_end_of_the_previous():
    d = [1.0, 1.5, 0.7, 1.2, 0.9]
    seq, context = run_game("none", d)
    s = seq.sequencer_state(context)
    starts, ends = starts_ends(s)
    np.testing.assert_allclose(starts, T0 + np.concatenate([[0], np.cumsum(d)[:-1]]))
    np.testing.assert_allclose(ends, T0 + np.cumsum(d))
    np.testing.assert_allclose(starts[1:], ends[:-1])
    assert s.finished and s.completion_time == pytest.approx(T0 + sum(d))
    assert s.predicted == (None,) * 5 and s.recognition_errors == () and s.failure is None
    assert s.serials == (1, 2, 3, 4, 5)


@pytest.mark.parametrize("mode", ["esec", "sec"])
def test_predicted_step_starts_at_the_prediction_when_its_agent_is_free(mode):
    """d 1.0 1.5 1.2 1.0 0.8, predicted 0.6 0.9 0.7 0.6 0.5 s after each start:
        a0 0-1.0 | a1 0.6-2.1 | a2 max(1.5, 1.0) = 1.5-2.7 | a3 max(2.2, 2.1) = 2.2-3.2
        a4 max(2.8, 2.7) = 2.8-3.6: every step at the previous one's prediction."""
    d, trig = [1.0, 1.5, 1.2, 1.0, 0.8], [0.6, 0.9, 0.7, 0.6, 0.5]
    seq, context = run_game(mode, d, trig)
    s = seq.sequencer_state(context)
    starts, ends = starts_ends(s)
    np.testing.assert_allclose(starts, T0 + np.array([0, 0.6, 1.5, 2.2, 2.8]))
    np.testing.assert_allclose(ends, T0 + np.array([1.0, 2.1, 2.7, 3.2, 3.6]))
    np.testing.assert_allclose(starts[1:], starts[:-1] + trig[:-1])  # the prediction moment
    np.testing.assert_allclose(s.predicted_at, starts + trig)
    assert s.predicted == ACTIONS and s.recognition_errors == ()
    assert s.completion_time == pytest.approx(T0 + 3.6)
    assert [trigger(s, k) for k in range(5)] == pytest.approx(trig)


def test_observer_waits_for_its_own_previous_action_as_timing_schedules():
    """d 2.0 3.0 1.0 2.5 2.0, predicted 0.5 0.8 0.4 1.0 0.6 s after each start:
        a0 (left)  0-2.0
        a1 (right) max(0 + 0.5, -)      = 0.5-3.5
        a2 (left)  max(0.5 + 0.8, 2.0)  = 2.0-3.0   predicted at 1.3, waits for a0
        a3 (right) max(2.0 + 0.4, 3.5)  = 3.5-6.0   predicted at 2.4, waits for a1
        a4 (left)  max(3.5 + 1.0, 3.0)  = 4.5-6.5   free: at the prediction
    complete at 6.5 (10.5 without prediction)."""
    d, trig = [2.0, 3.0, 1.0, 2.5, 2.0], [0.5, 0.8, 0.4, 1.0, 0.6]
    by_hand_starts, by_hand_ends = [0, 0.5, 2.0, 3.5, 4.5], [2.0, 3.5, 3.0, 6.0, 6.5]
    starts_rule, ends_rule = schedule(d, trig)
    np.testing.assert_allclose(starts_rule, by_hand_starts)
    np.testing.assert_allclose(ends_rule, by_hand_ends)

    seq, context = run_game("esec", d, trig)
    s = seq.sequencer_state(context)
    starts, ends = starts_ends(s)
    np.testing.assert_allclose(starts - T0, starts_rule, atol=1e-9)
    np.testing.assert_allclose(ends - T0, ends_rule, atol=1e-9)
    assert s.completion_time - T0 == pytest.approx(completion_time(d, trig))
    # predicted at 1.3 and 2.4 (after the start), acted on only when free
    np.testing.assert_allclose(np.array(s.predicted_at) - T0, [0.5, 1.3, 2.4, 4.5, 5.1])
    report = seq.GetOutputPort("report").Eval(context).to_json()
    assert report["completion_time"] == pytest.approx(T0 + 6.5)
    assert [a["start"] for a in report["actions"]] == pytest.approx(T0 + starts_rule)


def test_a_step_never_predicted_is_triggered_by_its_end():
    d, trig = [1.0, 1.5, 1.2, 1.0, 0.8], [0.6, None, 0.7, 0.6, 0.5]
    seq, context = run_game("esec", d, trig)
    s = seq.sequencer_state(context)
    assert s.predicted[1] is None and s.predicted_at[1] is None
    assert s.start[2] == pytest.approx(s.end[1])  # a1 0.6-2.1: a2 starts at 2.1
    starts_rule, _ = schedule(d, [0.6, 1.5, 0.7, 0.6, 0.5])  # trigger = duration
    np.testing.assert_allclose(np.array(s.start) - T0, starts_rule, atol=1e-9)
    assert trigger(s, 1) == pytest.approx(1.5)


def test_recognition_error_is_recorded_and_the_sequence_goes_on():
    d, trig = [1.0, 1.5, 1.2, 1.0, 0.8], [0.6, 0.9, 0.7, 0.6, 0.5]
    seq, context = run_game("esec", d, trig, labels={1: "push", 3: "stir"})
    s = seq.sequencer_state(context)
    assert s.finished and s.failure is None
    assert s.predicted == ("take_down", "push", "shake", "stir", "put_on_top")
    assert [(e.step, e.action, e.predicted) for e in s.recognition_errors] == [
        (1, "hide", "push"), (3, "push", "stir")]
    assert s.recognition_errors[0].t == pytest.approx(T0 + 0.6 + 0.9)
    # the next actions are the sequence's, on the same timeline as without the errors
    np.testing.assert_allclose(np.array(s.start) - T0, [0, 0.6, 1.5, 2.2, 2.8], atol=1e-9)
    assert seq.GetOutputPort("left_command").Eval(context).action == "put_on_top"
    assert seq.GetOutputPort("right_command").Eval(context).action == "push"
    errors = seq.GetOutputPort("report").Eval(context).to_json()["recognition_errors"]
    assert errors[0] == {"step": 1, "action": "hide", "predicted": "push",
                         "t": pytest.approx(T0 + 1.5)}


def test_failure_stops_the_sequence_with_the_report():
    d, trig = [1.0, 1.5, 1.2, 1.0, 0.8], [0.6, 0.9, 0.7, 0.6, 0.5]
    seq, context = run_game("esec", d, trig, fail={2: (0.3, "shake: IK failed")}, until=8.0)
    s = seq.sequencer_state(context)
    assert s.failure == sc.Failure(2, "shake", "shake: IK failed", pytest.approx(T0 + 1.8))
    assert s.start[3] is None and s.start[4] is None and s.serials == (1, 2, 3, 0, 0)
    assert not s.finished and s.completion_time is None
    # no further commands: each agent keeps its last one
    assert seq.GetOutputPort("left_command").Eval(context).serial == 3
    assert seq.GetOutputPort("right_command").Eval(context).serial == 2
    j = seq.GetOutputPort("report").Eval(context).to_json()
    assert j["failure"] == {"step": 2, "action": "shake", "reason": "shake: IK failed",
                            "t": pytest.approx(T0 + 1.8)}
    assert j["finished"] is False and j["completion_time"] is None
    assert j["actions"][2]["end"] is None and j["actions"][3]["start"] is None


# --- fixed inputs between AdvanceTo calls ----------------------------------------------

def fixed_sequencer(mode="none", steps=STEPS):
    seq = Sequencer(steps, mode, AGENTS, start_time=T0, update_rate=RATE)
    context = seq.CreateDefaultContext()
    for agent in AGENTS:
        seq.GetInputPort(f"{agent}_status").FixValue(context, RobotStatus())
    for k in range(len(steps)):
        seq.GetInputPort(f"prediction_{k}").FixValue(context, Prediction())
    return seq, context, Simulator(seq, context)


def test_stale_statuses_are_ignored():
    seq, context, sim = fixed_sequencer("none")
    left, right = seq.GetInputPort("left_status"), seq.GetInputPort("right_status")
    assert seq.GetOutputPort("left_command").Eval(context) == RobotCommand()  # serial 0
    sim.AdvanceTo(T0 + 0.05)  # between updates (an update at the end time is pending)
    cmd = seq.GetOutputPort("left_command").Eval(context)
    assert (cmd.serial, cmd.action) == (1, "take_down")
    # "done" of no command and "failed" of a command never given: not step 0's
    left.FixValue(context, RobotStatus(0, DONE))
    sim.AdvanceTo(T0 + 0.55)
    left.FixValue(context, RobotStatus(7, FAILED, reason="not mine"))
    sim.AdvanceTo(T0 + 1.05)
    s = seq.sequencer_state(context)
    assert s.end[0] is None and s.failure is None and s.start[1] is None
    left.FixValue(context, RobotStatus(1, DONE))
    sim.AdvanceTo(T0 + 1.25)
    s = seq.sequencer_state(context)
    assert s.end[0] == pytest.approx(T0 + 1.1) and s.start[1] == pytest.approx(T0 + 1.1)
    right.FixValue(context, RobotStatus(2, DONE))
    sim.AdvanceTo(T0 + 1.55)
    s = seq.sequencer_state(context)
    assert s.start[2] == pytest.approx(T0 + 1.3)
    cmd = seq.GetOutputPort("left_command").Eval(context)
    assert (cmd.serial, cmd.action, cmd.targets) == (3, "shake", ActionTargets())
    # the left status still reports step 0's serial 1 "done": stale for step 2
    sim.AdvanceTo(T0 + 2.05)
    s = seq.sequencer_state(context)
    assert s.end[2] is None and s.start[3] is None
    left.FixValue(context, RobotStatus(3, DONE))
    sim.AdvanceTo(T0 + 2.15)
    assert seq.sequencer_state(context).end[2] == pytest.approx(T0 + 2.1)
    windows = seq.GetOutputPort("windows").Eval(context)
    np.testing.assert_allclose(np.array(windows[:3], float),
                               T0 + np.array([[0, 1.1], [1.1, 1.3], [1.3, 2.1]]))
    assert windows[3][1] is None and windows[4] == (None, None)


def test_predictions_of_steps_not_started_do_not_count():
    """All predictors fixed to their action from t = 0: each step is predicted at the
    first update after it started, never before."""
    seq, context, sim = fixed_sequencer("esec")
    for k, step in enumerate(STEPS):
        seq.GetInputPort(f"prediction_{k}").FixValue(context, Prediction(action=step.action))
    sim.AdvanceTo(T0 + 0.15)
    s = seq.sequencer_state(context)
    assert s.start[:2] == pytest.approx((T0, T0 + 0.1)) and s.start[2] is None
    assert s.predicted_at[0] == pytest.approx(T0 + 0.1) and s.predicted_at[1] is None


def test_ports_and_names():
    seq = Sequencer(STEPS, "esec")
    inputs = [seq.get_input_port(i).get_name() for i in range(seq.num_input_ports())]
    outputs = [seq.get_output_port(i).get_name() for i in range(seq.num_output_ports())]
    assert inputs == ["left_status", "right_status"] + [f"prediction_{k}" for k in range(5)]
    assert outputs == ["left_command", "right_command", "windows", "report"]
    context = seq.CreateDefaultContext()
    assert seq.GetOutputPort("windows").Eval(context) == ((None, None),) * 5
    j = seq.GetOutputPort("report").Eval(context).to_json()
    assert set(j) == {"mode", "actions", "recognition_errors", "failure",
                      "completion_time", "finished"}
    assert j["actions"][1] == {"name": "hide", "agent": "right", "start": None, "end": None,
                               "predicted": None, "predicted_at": None}


@pytest.mark.parametrize("kwargs, match", [
    (dict(mode="ESEC"), "mode"),
    (dict(mode="oracle"), "mode"),
    (dict(steps=()), "at least one step"),
    (dict(steps=[SequenceStep("hide", "right")]), "must be by 'left'"),
    (dict(steps=["hide"]), "SequenceStep"),
    (dict(agents=("left", "left")), "distinct"),
    (dict(agents=("left",)), "distinct"),
    (dict(update_rate=0.0), "update_rate"),
])
def test_bad_arguments_raise_value_error(kwargs, match):
    args = dict(steps=STEPS, mode="esec")
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Sequencer(**args)


# --- the core alone ------------------------------------------------------------------

def test_core_advance_by_hand():
    steps = steps_of(("push", "hide", "shake"))
    n = sc.initial_state(3)
    idle = {"left": RobotStatus(), "right": RobotStatus()}
    none = [Prediction()] * 3
    assert sc.advance(steps, "esec", n, 0.4, 0.5, idle, none) is n  # before start_time
    s = sc.advance(steps, "esec", n, 0.5, 0.5, idle, none)
    assert s.start == (0.5, None, None) and s.serials == (1, 0, 0)
    assert sc.command(steps, s, "left") == RobotCommand(1, "push", ActionTargets())
    assert sc.command(steps, s, "right") == RobotCommand()
    # predicted at 0.8: step 1 starts then (right is free)
    s = sc.advance(steps, "esec", s, 0.8, 0.5, idle, [Prediction("push"), *none[1:]])
    assert s.predicted_at[0] == 0.8 and s.start[1] == 0.8
    # step 1 mis-predicted at 1.0 while left still busy: recorded, step 2 waits
    run = {"left": RobotStatus(1, RUNNING), "right": RobotStatus(2, RUNNING)}
    preds = [Prediction("push"), Prediction("stir"), Prediction()]
    s = sc.advance(steps, "esec", s, 1.0, 0.5, run, preds)
    assert s.recognition_errors == (sc.RecognitionError(1, "hide", "stir", 1.0),)
    assert s.start[2] is None
    # left done at 1.4: step 2 starts at max(0.8 + 0.2, 1.4)
    s = sc.advance(steps, "esec", s, 1.4, 0.5, {**run, "left": RobotStatus(1, DONE)}, preds)
    assert s.end[0] == 1.4 and s.start[2] == 1.4 and s.serials == (1, 2, 3)
    assert sc.windows(s) == ((0.5, 1.4), (0.8, None), (1.4, None))
    done = {"left": RobotStatus(3, DONE), "right": RobotStatus(2, DONE)}
    s = sc.advance(steps, "esec", s, 2.0, 0.5, done, preds)
    assert s.finished and s.completion_time == 2.0 and s.end == (1.4, 2.0, 2.0)
    assert sc.advance(steps, "esec", s, 2.1, 0.5, done, preds) is s  # stopped


def test_core_prediction_with_the_end_counts_after_it_does_not():
    """timing clips a trigger to the duration: a prediction seen at the update that
    sees the end still counts (trigger = duration); one seen later is no prediction."""
    steps = steps_of(("push", "hide", "shake"))
    s = sc.advance(steps, "sec", sc.initial_state(3), 0.5, 0.5, {}, [])
    done = {"left": RobotStatus(1, DONE)}
    with_end = sc.advance(steps, "sec", s, 1.0, 0.5, done, [Prediction("push")])
    assert with_end.predicted[0] == "push" and trigger(with_end, 0) == pytest.approx(0.5)
    late = sc.advance(steps, "sec", s, 1.0, 0.5, done, [Prediction()])
    assert late.start[1] == 1.0
    after = sc.advance(steps, "sec", late, 1.1, 0.5,
                       {"left": RobotStatus(1, DONE), "right": RobotStatus(2, RUNNING)},
                       [Prediction("push"), Prediction()])
    assert after.predicted[0] is None and trigger(after, 0) == pytest.approx(0.5)


def test_core_mode_none_ignores_predictions_and_completion_is_the_last_to_end():
    """In mode "none" the prediction source is never asked; a long step 1 outlasting the
    last step 2 makes the completion step 1's end (timing.completion_time)."""
    steps = steps_of(("push", "hide", "shake"))

    def no_predictions(k):
        raise AssertionError("asked for a prediction in mode none")

    s = sc.advance(steps, "none", sc.initial_state(3), 0.0, 0.0, {}, no_predictions)
    s = sc.advance(steps, "none", s, 1.0, 0.0, {"left": RobotStatus(1, DONE)}, no_predictions)
    s = sc.advance(steps, "none", s, 2.0, 0.0, {"left": RobotStatus(1, DONE),
                                               "right": RobotStatus(2, DONE)},
                   no_predictions)
    s = sc.advance(steps, "none", s, 3.0, 0.0, {"left": RobotStatus(3, DONE),
                                               "right": RobotStatus(2, DONE)},
                   no_predictions)
    assert s.start == (0.0, 1.0, 2.0) and s.end == (1.0, 2.0, 3.0) and s.finished
    # step 2 by left ends before step 1 by right (mode esec, predicted at once)
    preds = [Prediction("push"), Prediction("hide"), Prediction()]
    st = {"left": RobotStatus(1, RUNNING), "right": RobotStatus()}
    s = sc.advance(steps, "esec", sc.initial_state(3), 0.0, 0.0, st, preds)
    s = sc.advance(steps, "esec", s, 0.1, 0.0, st, preds)
    s = sc.advance(steps, "esec", s, 0.5, 0.0, {"left": RobotStatus(1, DONE),
                                               "right": RobotStatus(2, RUNNING)}, preds)
    assert s.start == (0.0, 0.1, 0.5)
    s = sc.advance(steps, "esec", s, 0.9, 0.0, {"left": RobotStatus(3, DONE),
                                               "right": RobotStatus(2, RUNNING)}, preds)
    assert not s.finished and s.end[2] == 0.9
    s = sc.advance(steps, "esec", s, 3.0, 0.0, {"left": RobotStatus(3, DONE),
                                               "right": RobotStatus(2, DONE)}, preds)
    assert s.finished and s.completion_time == 3.0


def test_core_checks():
    steps = steps_of(ACTIONS, ("a", "b"))
    assert sc.check_steps(list(steps), ("a", "b")) == steps
    with pytest.raises(ValueError, match="alternate"):
        sc.check_steps(steps_of(ACTIONS, ("b", "a")), ("a", "b"))
    assert sc.serial_of(0) == 1
    with pytest.raises(ValueError, match="mode"):
        sc.check_mode("none ")
    with pytest.raises(ValueError, match="no action"):
        sc.check_steps([SequenceStep("", "left")], AGENTS)

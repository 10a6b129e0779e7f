"""``Sequencer``: the Drake System that runs the two-agent game (docs/design.md section
"Robot cell", the game).

It gives each robot its commands in turn and decides, from the robots' statuses and the
Predictors' outputs, when the observing agent starts its next action -- the timing rule
of esec_drake.game.timing, applied online (numpy/pure-python core:
esec_drake.game.sequencer_core).
"""
from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from esec_drake.game import sequencer_core
from esec_drake.game.sequencer_core import SequencerReport, SequencerState
from esec_drake.prediction.predictor_core import Prediction
from esec_drake.robot.commands import RobotCommand, RobotStatus


class Sequencer(LeafSystem):
    """The game: step k (a SequenceStep) is done by ``agents[k % 2]``.

    .. pydrake_system::

        name: Sequencer
        input_ports:
        - <agent>_status   (one per agent, e.g. left_status, right_status)
        - prediction_0 ... prediction_<n-1>
        output_ports:
        - <agent>_command  (one per agent)
        - windows
        - report

    Inputs: ``<agent>_status`` (RobotStatus of that agent's robot); ``prediction_<k>``
    (Prediction of the Predictor watching step k; not evaluated in mode "none", so they
    may be left unconnected then). Outputs: ``<agent>_command`` (RobotCommand: the
    agent's latest step, serial k + 1 for step k; serial 0 before its first),
    ``windows`` (tuple of (start, end) per step, None where not started / not ended: the
    span of camera frames the Predictor watching step k sees) and ``report``
    (SequencerReport, with ``to_json()``). All outputs depend on the state only.

    The SequencerState is abstract state, advanced by a periodic unrestricted update at
    ``update_rate`` Hz from ``start_time`` (when step 0 is issued).
    """

    def __init__(self, steps, mode: str, agents=("left", "right"), start_time: float = 0.5,
                 update_rate: float = 30.0):
        """
        Args:
            steps: the SequenceSteps in order, step k by ``agents[k % 2]``
                (esec_drake.diagrams.robot_game builds them from a sequence scenario).
            mode: "none" (the next step starts when the current one ends), "sec" or
                "esec" (when the current one is predicted).
            agents: the two agents' names; step k must be by ``agents[k % 2]``.
            start_time: sim time (s) step 0 is issued.
            update_rate: Hz at which statuses and predictions are looked at.
        """
        super().__init__()
        self._mode = sequencer_core.check_mode(mode)
        self._agents = sequencer_core.check_agents(agents)
        self._steps = sequencer_core.check_steps(steps, self._agents)
        if not update_rate > 0:
            raise ValueError(f"update_rate must be > 0, got {update_rate}")
        if not start_time >= 0:
            raise ValueError(f"start_time must be >= 0, got {start_time}")
        self._start_time = float(start_time)
        n = len(self._steps)

        self._status_ports = {
            a: self.DeclareAbstractInputPort(f"{a}_status", AbstractValue.Make(RobotStatus()))
            for a in self._agents}
        self._prediction_ports = [
            self.DeclareAbstractInputPort(f"prediction_{k}", AbstractValue.Make(Prediction()))
            for k in range(n)]
        self._state = self.DeclareAbstractState(
            AbstractValue.Make(sequencer_core.initial_state(n)))
        deps = {self.all_state_ticket()}
        for a in self._agents:
            self.DeclareAbstractOutputPort(
                f"{a}_command", lambda: AbstractValue.Make(RobotCommand()),
                lambda context, output, a=a: output.set_value(
                    sequencer_core.command(self._steps, self.sequencer_state(context), a)),
                prerequisites_of_calc=deps)
        empty = tuple((None, None) for _ in range(n))
        self.DeclareAbstractOutputPort(
            "windows", lambda: AbstractValue.Make(empty),
            lambda context, output: output.set_value(
                sequencer_core.windows(self.sequencer_state(context))),
            prerequisites_of_calc=deps)
        self.DeclareAbstractOutputPort(
            "report", lambda: AbstractValue.Make(
                SequencerReport(self._steps, self._mode, sequencer_core.initial_state(n))),
            lambda context, output: output.set_value(self.report(context)),
            prerequisites_of_calc=deps)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / update_rate, self._start_time,
                                                    self._Update)

    # --- accessors -------------------------------------------------------------------

    def sequencer_state(self, context) -> SequencerState:
        return context.get_abstract_state(self._state).get_value()

    def report(self, context) -> SequencerReport:
        return SequencerReport(self._steps, self._mode, self.sequencer_state(context))

    # --- the update ------------------------------------------------------------------

    def _Update(self, context, state):
        current = self.sequencer_state(context)
        if current.stopped:
            return
        updated = sequencer_core.advance(
            self._steps, self._mode, current, context.get_time(), self._start_time,
            lambda agent: self._status_ports[agent].Eval(context),
            lambda k: self._prediction_ports[k].Eval(context))
        if updated is not current:
            state.get_mutable_abstract_state(self._state).set_value(updated)

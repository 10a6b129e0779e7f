"""``Relations``: the Drake System that turns object observations into relation frames."""
from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.event_chain.relations_core import relation_frame, trim_history
from esec_drake.perception.observations import ObjectObservations, View


class Relations(LeafSystem):
    """T/N, SSR and DSR between every pair of objects (numpy core: relations_core).

    .. pydrake_system::

        name: Relations
        input_ports:
        - observations
        output_ports:
        - relations

    Input ``observations`` (ObjectObservations); output ``relations`` (RelationFrame) for
    the observations now. The DSR window's past frames are abstract state, appended by a
    periodic update at ``frame_rate`` Hz from
    ``start_time``; the output is computed from that history and
    the current input, so downstream systems updating at the same instant see this
    frame's relations, not the previous one's.

    A frame in which no hand is visible gets no relations (touching False, SSR and DSR
    ""), only its place in the DSR window: a chain reads nothing of it but its time
    (``esec_core.step``). In the robots' game most frames are so (each step's gate hides
    the hand outside the step's window), and computing them took 6 % of its time.
    """

    def __init__(self, names, kinds, view: View = View(), params: RelationParams = RelationParams(),
                 frame_rate: float = 30.0, start_time: float = 0.0):
        super().__init__()
        self._rotation = view.rotation()
        self._params = params
        proto_obs = ObjectObservations.nothing_seen(names, kinds)
        self.DeclareAbstractInputPort("observations", AbstractValue.Make(proto_obs))
        proto = relation_frame(proto_obs, (), self._rotation, params)
        self._history = self.DeclareAbstractState(AbstractValue.Make(()))
        # (RelationFrame, FrameSnapshot) of the current input, shared by the output port
        # and the history update so that each frame is computed once.
        self._current = self.DeclareCacheEntry(
            "current_relations",
            ValueProducer(allocate=AbstractValue.Make(proto).Clone, calc=self._CalcCurrent),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_state_ticket()})
        self.DeclareAbstractOutputPort("relations", lambda: AbstractValue.Make(proto[0]),
                                       self._CalcRelations,
                                       prerequisites_of_calc={self._current.ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / frame_rate, start_time, self._UpdateHistory)

    def _CalcCurrent(self, context, value):
        obs = self.get_input_port(0).Eval(context)
        history = context.get_abstract_state(self._history).get_value()
        # A frame already remembered (same time) is not its own past.
        if history and history[-1].t >= obs.t - 1e-12:
            history = history[:-1]
        value.set_value(relation_frame(obs, history, self._rotation, self._params,
                                       with_hand_only=True))

    def _CalcRelations(self, context, output):
        output.set_value(self._current.Eval(context)[0])

    def _UpdateHistory(self, context, state):
        obs = self.get_input_port(0).Eval(context)
        history = context.get_abstract_state(self._history).get_value()
        if history and history[-1].t >= obs.t - 1e-12:
            return  # no new frame since the last update
        _, snapshot = self._current.Eval(context)
        state.get_mutable_abstract_state(self._history).set_value(
            trim_history(history + (snapshot,), obs.t, self._params.dsr_window))

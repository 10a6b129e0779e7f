"""``EsecAccumulator``: the Drake System that builds the event chain as frames arrive."""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from esec_drake.event_chain import esec_core
from esec_drake.event_chain.port_types import Esec, RelationFrame
from esec_drake.event_chain.relation_params import RelationParams


class EsecAccumulator(LeafSystem):
    """Roles, columns and flicker suppression (numpy core: esec_core).

    .. pydrake_system::

        name: EsecAccumulator
        input_ports:
        - relations
        output_ports:
        - esec

    Input ``relations`` (RelationFrame); output ``esec`` (Esec, the chain so far, with
    ``tot`` = the hand's time in view so far: its columns are the ones no later change
    can join, see esec_core). ``final_esec`` is the chain at the end of an observation,
    with the changes still waiting for a column put into columns. The ``ChainState`` is
    abstract state, advanced by a periodic update at ``frame_rate`` Hz from
    ``start_time``; a frame is processed once.
    """

    def __init__(self, names, kinds, params: RelationParams = RelationParams(),
                 frame_rate: float = 30.0, start_time: float = 0.0):
        super().__init__()
        self._params = params
        n = len(names)
        proto = RelationFrame(0.0, -1, tuple(names), tuple(kinds), np.zeros(n, bool),
                              np.zeros(n, bool), np.zeros((n, n), bool),
                              np.full((n, n), "", object), np.full((n, n), "", object))
        self.DeclareAbstractInputPort("relations", AbstractValue.Make(proto))
        self._chain = self.DeclareAbstractState(
            AbstractValue.Make((esec_core.initial_state(names, kinds), -1)))
        self.DeclareAbstractOutputPort(
            "esec", lambda: AbstractValue.Make(Esec({}, ())), self._CalcEsec,
            prerequisites_of_calc={self.all_state_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / frame_rate, start_time, self._Step)

    def chain_state(self, context) -> esec_core.ChainState:
        return context.get_abstract_state(self._chain).get_value()[0]

    def final_esec(self, context) -> Esec:
        """The whole chain once the observation has ended (``context`` is this
        System's)."""
        return esec_core.to_esec(self.chain_state(context), flush=True, params=self._params)

    def _Step(self, context, state):
        chain, last_frame = context.get_abstract_state(self._chain).get_value()
        frame = self.get_input_port(0).Eval(context)
        if frame.frame == last_frame:
            return
        state.get_mutable_abstract_state(self._chain).set_value(
            (esec_core.step(chain, frame, self._params), frame.frame))

    def _CalcEsec(self, context, output):
        output.set_value(esec_core.to_esec(self.chain_state(context)))

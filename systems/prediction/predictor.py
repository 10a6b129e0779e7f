"""``Predictor``: the Drake System that predicts the action as the event chain grows."""
from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from esec_drake.event_chain.port_types import Esec
from esec_drake.prediction import predictor_core
from esec_drake.prediction.predictor_core import Prediction, PredictState, TemplateLibrary


class Predictor(LeafSystem):
    """Early action prediction against a template library (numpy core: predictor_core).

    .. pydrake_system::

        name: Predictor
        input_ports:
        - esec
        output_ports:
        - prediction

    Input ``esec`` (Esec, the chain so far, as EsecAccumulator outputs it); output
    ``prediction`` (Prediction). The ``PredictState`` (the current Prediction, how many
    input columns were processed, the comparison with every template so far) is abstract state,
    advanced by a periodic unrestricted update at ``frame_rate`` Hz from ``start_time``:
    each new column is compared once, in order; the first decision stands.
    """

    def __init__(self, library: TemplateLibrary, frame_rate: float = 30.0,
                 start_time: float = 0.0):
        super().__init__()
        self._library = library
        library.arrays  # encode the templates now, not during the first update
        self.DeclareAbstractInputPort("esec", AbstractValue.Make(Esec({}, ())))
        self._state = self.DeclareAbstractState(
            AbstractValue.Make(predictor_core.initial_state(library)))
        self.DeclareAbstractOutputPort(
            "prediction", lambda: AbstractValue.Make(Prediction(mode=library.mode)),
            self._CalcPrediction, prerequisites_of_calc={self.all_state_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / frame_rate, start_time, self._Update)

    def predict_state(self, context) -> PredictState:
        return context.get_abstract_state(self._state).get_value()

    def _Update(self, context, state):
        current = self.predict_state(context)
        if current.prediction.action is not None:
            return  # the first decision stands
        esec = self.get_input_port(0).Eval(context)
        updated = predictor_core.advance(self._library, current, esec)
        if updated is not current:
            state.get_mutable_abstract_state(self._state).set_value(updated)

    def _CalcPrediction(self, context, output):
        output.set_value(self.predict_state(context).prediction)

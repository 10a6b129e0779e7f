"""``ObservationGate``: one step of the robots' game sees the camera only while it lasts.

In the game each action gets an event chain of its own, watched by the other robot. The
gate passes the perception's observations to that action's chain from the moment the
action starts until it ends and, outside that window, the same frames with the hand
unseen: the accumulator makes no column while the hand is not seen, so the chain starts
when the action does and stands still after it (esec_drake.event_chain.esec_core). Those frames also go
without point clouds: their relations are never used, only their boxes (for the DSR
window of the first frames inside), and without clouds Relations judges touching by the
boxes alone instead of querying k-d trees -- most of a closed chain's cost.

The two robots' hands are rows of one perception (one segmentation of each camera frame
for all steps); a gate passes the rows its step's chain reads (``rows``: the acting
robot's hand, the table, the objects) under the chain's names (``names``: the hand as
"hand").

Input ``observations`` (ObjectObservations) and ``windows`` (a tuple of (start, end) per
step, None where not yet known, as the Sequencer outputs them); output ``observations``.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from esec_drake.perception.observations import HAND, ObjectObservations


def open_at(window, t: float) -> bool:
    """Whether ``t`` lies in ``window`` = (start, end); None start: not started; None
    end: still going."""
    if window is None or window[0] is None or t < window[0]:
        return False
    return window[1] is None or t <= window[1]


def outside_window(observations: ObjectObservations) -> ObjectObservations:
    """The frame with the hand unseen and no point clouds."""
    hand = np.array([k == HAND for k in observations.kinds], dtype=bool)
    boxes = observations.boxes.copy()
    boxes[hand] = np.nan
    return replace(observations, visible=observations.visible & ~hand, boxes=boxes,
                   clouds=None)


def select_rows(observations: ObjectObservations, rows, names) -> ObjectObservations:
    """The frame with only ``rows`` (in that order), named ``names``."""
    rows = list(rows)
    clouds = observations.clouds
    if clouds is not None:
        clouds = tuple(clouds[i] for i in rows)
    return replace(observations, names=tuple(names),
                   kinds=tuple(observations.kinds[i] for i in rows),
                   boxes=observations.boxes[rows], visible=observations.visible[rows],
                   destroyed=observations.destroyed[rows], clouds=clouds)


class ObservationGate(LeafSystem):
    """Passes step ``step``'s frames while its window is open (only ``rows``, named
    ``names``, when given).

    .. pydrake_system::

        name: ObservationGate
        input_ports:
        - observations
        - windows
        output_ports:
        - observations
    """

    def __init__(self, step: int, rows=None, names=None):
        super().__init__()
        self._step = int(step)
        if (rows is None) != (names is None) or (rows is not None and len(rows) != len(names)):
            raise ValueError("ObservationGate: give rows and names together, one name per row")
        self._rows = None if rows is None else tuple(int(r) for r in rows)
        self._names = None if names is None else tuple(names)
        self.DeclareAbstractInputPort("observations", AbstractValue.Make(ObjectObservations.nothing_seen()))
        self.DeclareAbstractInputPort("windows", AbstractValue.Make(()))
        self.DeclareAbstractOutputPort("observations",
                                       lambda: AbstractValue.Make(ObjectObservations.nothing_seen()),
                                       self._CalcObservations)

    def _CalcObservations(self, context, output):
        observations = self.get_input_port(0).Eval(context)
        if self._rows is not None:
            observations = select_rows(observations, self._rows, self._names)
        windows = self.get_input_port(1).Eval(context)
        window = windows[self._step] if self._step < len(windows) else None
        output.set_value(observations if open_at(window, observations.t)
                         else outside_window(observations))

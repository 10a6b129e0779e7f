"""``TrackSource``: replays recorded tracks as a perception front-end.

It stands where ``ObjectPerception`` or ``GeometryOracle`` stand in the closed loop, so
recorded motion runs through the same Relations -> EsecAccumulator -> Predictor chain.
Times are seconds: the context time is read as the tracks file's clock (frame 0's ``t``
is not shifted to 0). Boxes and clouds are metres in the tracks' world frame.
"""
from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from esec_drake.perception.tracks_file import Tracks


class TrackSource(LeafSystem):
    """Recorded tracks replayed as observations (numpy core: tracks_file).

    .. pydrake_system::

        name: TrackSource
        output_ports:
        - observations

    Output port ``observations`` (``ObjectObservations``): the tracks frame at time t.

    The frame shown is the last one whose time is <= the context time (within
    ``TIME_TOLERANCE``); before the first frame, frame 0. The output depends on time only
    and the system has no state: the tracks are fixed at construction.
    """

    def __init__(self, tracks: Tracks):
        super().__init__()
        self._tracks = tracks
        prototype = tracks.observations(0)
        self.DeclareAbstractOutputPort(
            "observations", lambda: AbstractValue.Make(prototype), self._CalcObservations,
            prerequisites_of_calc={self.time_ticket()})

    def _CalcObservations(self, context, output):
        frame = self._tracks.frame_at(context.get_time())
        output.set_value(self._tracks.observations(frame))

"""``HandController``: the three-finger hand opens and closes on command.

Input ``hand_command`` = [aperture (m, the distance between the thumb's pad and the
fingers' pads), its rate (m/s)]; output ``desired_state`` = the six finger joints'
desired positions and velocities for the plant's PD actuators: the angles that put the
pads that far apart at the grasp frame's height (esec_drake.robot.hand_geometry), blending into
the open hand above the widest grasp.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from esec_drake.robot.action_plans import OPEN_APERTURE
from esec_drake.robot.hand_geometry import OPEN_FINGER_ANGLES, closed_finger_angles

WIDEST_GRASP = 0.12  # m, the widest aperture closed_finger_angles covers


def finger_angles(aperture: float) -> np.ndarray:
    """The six finger angles for a pad-to-pad ``aperture`` (m)."""
    if aperture >= OPEN_APERTURE:
        return np.asarray(OPEN_FINGER_ANGLES, float)
    if aperture <= WIDEST_GRASP:
        return np.asarray(closed_finger_angles(max(aperture, 0.0)), float)
    s = (aperture - WIDEST_GRASP) / (OPEN_APERTURE - WIDEST_GRASP)
    return (1.0 - s) * np.asarray(closed_finger_angles(WIDEST_GRASP)) + s * np.asarray(OPEN_FINGER_ANGLES)


class HandController(LeafSystem):
    """Finger set-points from an aperture command.

    .. pydrake_system::

        name: HandController
        input_ports:
        - hand_command
        output_ports:
        - desired_state
    """

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("hand_command", 2)
        self.DeclareVectorOutputPort("desired_state", 2 * len(OPEN_FINGER_ANGLES), self._CalcDesired)

    def _CalcDesired(self, context, output: BasicVector):
        aperture, rate = self.get_input_port(0).Eval(context)
        q = finger_angles(aperture)
        h = 1e-4
        v = (finger_angles(aperture + h) - finger_angles(aperture - h)) / (2 * h) * rate
        output.SetFromVector(np.concatenate([q, v]))

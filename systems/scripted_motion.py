"""``ScriptedMotion``: plays a block-world choreography as MultibodyPlant positions."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from systems.choreography import Choreography


class ScriptedMotion(LeafSystem):
    """Output ``positions``: the plant's generalized positions q(t) from the script.

    Every scripted object is a free body (quaternion w, x, y, z then x, y, z). The values
    depend on time only; feed them to ``MultibodyPositionToGeometryPose`` to move the
    geometry in SceneGraph. The block-world objects do not rotate, so quaternions stay
    identity.
    """

    def __init__(self, plant, choreography: Choreography, bodies: dict):
        """``bodies`` maps an object name of the choreography to its free body in plant."""
        super().__init__()
        self._choreography = choreography
        self._slots = []
        for name, body in bodies.items():
            if not body.is_floating_base_body():
                raise ValueError(f"{name}: body {body.name()} is not a free body")
            self._slots.append((name, body.floating_positions_start()))
        self._nq = plant.num_positions()
        self.DeclareVectorOutputPort("positions", BasicVector(self._nq), self._CalcPositions,
                                     prerequisites_of_calc={self.time_ticket()})

    def _CalcPositions(self, context, output):
        t = context.get_time()
        q = np.zeros(self._nq)
        for name, start in self._slots:
            q[start:start + 4] = (1.0, 0.0, 0.0, 0.0)
            q[start + 4:start + 7] = self._choreography.centre(name, t)
        output.SetFromVector(q)

"""``ScriptedMotion``: plays a block-world choreography as MultibodyPlant positions."""
from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from esec_drake.block_world.choreography import Choreography


class ScriptedMotion(LeafSystem):
    """A block-world choreography as the plant's positions (numpy core: choreography).

    .. pydrake_system::

        name: ScriptedMotion
        output_ports:
        - positions
        - destroyed

    Outputs ``positions``, the plant's generalized positions q(t) from the script, and
    ``destroyed``, 1.0 for each of ``names`` that the script has split (else 0.0).

    Every scripted object is a free body (quaternion w, x, y, z then x, y, z). The values
    depend on time only; feed ``positions`` to ``MultibodyPositionToGeometryPose`` to
    move the geometry in SceneGraph, ``destroyed`` to the perception front-end.
    """

    def __init__(self, plant, choreography: Choreography, bodies: dict, names=()):
        """``bodies`` maps an object name of the choreography to its free body in plant;
        ``names`` orders the ``destroyed`` output (all scene objects)."""
        super().__init__()
        self._choreography = choreography
        self._slots = []
        for name, body in bodies.items():
            if not body.is_floating_base_body():
                raise ValueError(f"{name}: body {body.name()} is not a free body")
            self._slots.append((name, body.floating_positions_start()))
        self._nq = plant.num_positions()
        self._names = tuple(names)
        self.DeclareVectorOutputPort("positions", BasicVector(self._nq), self._CalcPositions,
                                     prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort("destroyed", BasicVector(len(self._names)),
                                     self._CalcDestroyed,
                                     prerequisites_of_calc={self.time_ticket()})

    def _CalcPositions(self, context, output):
        t = context.get_time()
        q = np.zeros(self._nq)
        for name, start in self._slots:
            R, p = self._choreography.pose(name, t)
            q[start:start + 4] = RotationMatrix(R).ToQuaternion().wxyz()
            q[start + 4:start + 7] = p
        output.SetFromVector(q)

    def _CalcDestroyed(self, context, output):
        t = context.get_time()
        output.SetFromVector([float(self._choreography.destroyed(n, t)) for n in self._names])

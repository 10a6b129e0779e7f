"""``GraspMonitor``: the simulator's monitor that makes grasps hold, and ends a run on a fault.

Objects move only because a hand moves them. Every (hand, object) pair has a SAP weld
constraint, declared before the plant is finalized (``declare_grasp_welds``) and kept
inactive; it holds the object at its grasp pose in the hand (the grasp frame at the
object's grasp point, esec_drake.robot.action_plans.grasp_offset). The monitor, called by the
Simulator after every step, switches it on when the fingers have closed on the object
(the robot's status says it should hold it, the closure has reached ``close_at`` and the
object's grasp point is within ``tolerance`` of the grasp frame) and off when the
fingers start to open. Welds cannot be re-posed at run time in Drake, so the weld
corrects the small remaining offset (reported as ``grasp_offsets``: metres, per grasp).

Faults end the run cleanly (the monitor returns ReachedTermination and keeps a Fault):
- a missed grasp: the fingers closed, the object's grasp point is not between them;
- an object that is not held moves more than ``tolerance`` from where it was last put
  (it fell, was knocked or slid away);
- an arm joint outside its position limits;
- a robot whose action planning failed (IK, an object not seen).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus

from esec_drake.robot.action_plans import grasp_offset
from esec_drake.robot.commands import FAILED


@dataclass(frozen=True)
class Fault:
    """What went wrong, with which object, at what sim time."""

    what: str
    object: str
    t: float
    detail: str

    def message(self) -> str:
        return f"{self.what} ({self.object}) at t={self.t:.2f} s: {self.detail}"


def declare_grasp_welds(plant, palm_body, X_PalmGrasp: RigidTransform, R_ObjectGrasp,
                        object_bodies: dict) -> dict:
    """Weld constraints palm <-> each object at its grasp pose; returns name -> id."""
    welds = {}
    for name, body in object_bodies.items():
        X_OQ = RigidTransform(R_ObjectGrasp, grasp_offset(name))
        welds[name] = plant.AddWeldConstraint(palm_body, X_PalmGrasp, body, X_OQ)
    return welds


@dataclass
class MonitoredRobot:
    """What the monitor needs of one robot: its DmpTrajectorySource, its grasp frame,
    its welds (object -> constraint id) and its arm's joint limits."""

    name: str
    source: object
    grasp_frame: object
    welds: dict
    arm_instance: object
    q_lower: np.ndarray
    q_upper: np.ndarray


class GraspMonitor:
    """Called as ``simulator.set_monitor(monitor)``; see the module docstring."""

    def __init__(self, plant, robots: list[MonitoredRobot], object_bodies: dict,
                 tolerance: float = 0.015, close_at: float = 0.95,
                 joint_margin: float = 0.01):
        self._plant = plant
        self._robots = robots
        self._bodies = object_bodies
        self._tolerance = tolerance
        self._close_at = close_at
        self._margin = joint_margin
        self.fault: Fault | None = None
        self.grasp_offsets: list[tuple[str, str, float, float]] = []  # robot, obj, t, m
        self._rest: dict[str, np.ndarray] = {}
        self._held: dict[str, str] = {}  # object -> robot

    def initialize(self, root_context) -> None:
        """Every weld off; every object's rest position is where it starts."""
        context = self._plant.GetMyContextFromRoot(root_context)
        for robot in self._robots:
            for cid in robot.welds.values():
                self._plant.SetConstraintActiveStatus(context, cid, False)
        self._rest = {n: self._position(context, n) for n in self._bodies}
        self._held = {}
        self.fault = None
        self.grasp_offsets = []

    def _position(self, context, name: str) -> np.ndarray:
        return self._plant.EvalBodyPoseInWorld(context, self._bodies[name]).translation().copy()

    def _grasp_point(self, context, name: str) -> np.ndarray:
        X_WO = self._plant.EvalBodyPoseInWorld(context, self._bodies[name])
        return X_WO.multiply(grasp_offset(name))

    def _fail(self, what, obj, t, detail):
        self.fault = Fault(what, obj, t, detail)
        return EventStatus.ReachedTermination(self._plant, self.fault.message())

    def __call__(self, root_context):
        if self.fault is not None:
            return EventStatus.ReachedTermination(self._plant, self.fault.message())
        context = self._plant.GetMyContextFromRoot(root_context)
        t = root_context.get_time()
        for robot in self._robots:
            status = robot.source.GetOutputPort("status").Eval(
                robot.source.GetMyContextFromRoot(root_context))
            if status.state == FAILED:
                return self._fail("planning failed", status.object, t, status.reason)
            q = self._plant.GetPositions(context, robot.arm_instance)
            bad = np.flatnonzero((q < robot.q_lower - self._margin) | (q > robot.q_upper + self._margin))
            if bad.size:
                return self._fail("joint limit", robot.name, t,
                                  f"arm joint {bad[0] + 1} at {q[bad[0]]:.3f} rad")
            wanted = status.holding if status.closure >= self._close_at else ""
            for name, cid in robot.welds.items():
                on = self._held.get(name) == robot.name
                if name == wanted and not on and status.closure >= self._close_at:
                    X_WG = robot.grasp_frame.CalcPoseInWorld(context)
                    offset = float(np.linalg.norm(self._grasp_point(context, name)
                                                  - X_WG.translation()))
                    if offset > self._tolerance:
                        return self._fail("missed grasp", name, t,
                                          f"{robot.name} closed its fingers {offset * 100:.1f} cm "
                                          f"from the object's grasp point")
                    self._plant.SetConstraintActiveStatus(context, cid, True)
                    self._held[name] = robot.name
                    self.grasp_offsets.append((robot.name, name, t, offset))
                elif on and name != wanted:
                    self._plant.SetConstraintActiveStatus(context, cid, False)
                    del self._held[name]
                    self._rest[name] = self._position(context, name)
        for name in self._bodies:
            if name in self._held:
                continue
            moved = float(np.linalg.norm(self._position(context, name) - self._rest[name]))
            if moved > self._tolerance:
                return self._fail("object moved", name, t,
                                  f"not held, it moved {moved * 100:.1f} cm from where it was "
                                  f"put (fell, knocked or slid)")
        return EventStatus.Succeeded()

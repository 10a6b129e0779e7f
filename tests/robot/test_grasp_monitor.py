"""The grasp monitor (esec_drake.robot.grasp_monitor) on a small SAP plant: a table, a 5 cm
block and a "palm" moved in x and z by PD-controlled prismatic joints (desired state
from a trajectory), with a fake robot source whose RobotStatus follows a schedule."""
from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import AddContactMaterial, Box, HalfSpace, ProximityProperties, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator, SimulatorStatus
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from esec_drake.robot.commands import FAILED, RUNNING, RobotStatus
from esec_drake.robot.grasp_monitor import Fault, GraspMonitor, MonitoredRobot, declare_grasp_welds

BLOCK = 0.05
BLOCK_Z = 0.5 * BLOCK      # the block's centre, resting on the table (top at z = 0)


def contact(stiffness=1e5):
    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=stiffness,
                       friction=CoulombFriction(0.6, 0.5), properties=props)
    return props


class FakeSource(LeafSystem):
    """A robot source whose status follows ``schedule(t) -> RobotStatus``."""

    def __init__(self, schedule):
        super().__init__()
        self._schedule = schedule
        self.DeclareAbstractOutputPort("status", lambda: AbstractValue.Make(RobotStatus()),
                                       self._calc, prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output):
        output.set_value(self._schedule(context.get_time()))


def grasping(close_from=0.3, closed_at=0.5, open_at=None, state=RUNNING, reason=""):
    """Closure 0 -> 1 over [close_from, closed_at]; holding block_1 from closed_at until
    open_at (None: never closes)."""
    def schedule(t):
        if close_from is None:
            return RobotStatus(1, state, "take_down", "block_1", reason=reason)
        closure = float(np.clip((t - close_from) / (closed_at - close_from), 0.0, 1.0))
        holding = "block_1" if closed_at <= t and (open_at is None or t < open_at) else ""
        if open_at is not None and t >= open_at:
            closure = 0.0
        return RobotStatus(1, state, "take_down", "block_1", closure=closure,
                           holding=holding, reason=reason)
    return schedule


@dataclass
class Cell:
    simulator: Simulator
    plant: object
    monitor: GraspMonitor
    block: object
    weld: object
    grasp_frame: object

    @property
    def plant_context(self):
        return self.plant.GetMyContextFromRoot(self.simulator.get_context())

    def block_position(self):
        return self.plant.EvalBodyPoseInWorld(self.plant_context, self.block).translation()

    def palm_position(self):
        return self.grasp_frame.CalcPoseInWorld(self.plant_context).translation()

    def weld_on(self):
        return self.plant.GetConstraintActiveStatus(self.plant_context, self.weld)


def build(waypoints, schedule, palm_radius=None, q_lower=(-1.0, -1.0), q_upper=(1.0, 1.0)):
    """``waypoints``: (t, x, z) of the palm's grasp point (piecewise linear);
    ``palm_radius``: a collision sphere on the palm (to push the block with)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.01, discrete_contact_approximation="sap"), builder)
    # the table: a body welded to the world, its top (a half space: box-box point
    # contact lets the block sink in) the plane z = 0
    table = plant.AddRigidBody("table", SpatialInertia.SolidBoxWithMass(10.0, 1.0, 1.0, 0.1))
    plant.WeldFrames(plant.world_frame(), table.body_frame(), RigidTransform())
    plant.RegisterCollisionGeometry(table, RigidTransform(), HalfSpace(), "table", contact())
    block_instance = plant.AddModelInstance("block_1")
    block = plant.AddRigidBody("block_1", block_instance,
                               SpatialInertia.SolidBoxWithMass(0.1, BLOCK, BLOCK, BLOCK))
    plant.RegisterCollisionGeometry(block, RigidTransform(), Box(BLOCK, BLOCK, BLOCK),
                                    "block", contact())
    plant.SetDefaultFloatingBaseBodyPose(block, RigidTransform([0.0, 0.0, BLOCK_Z]))
    arm = plant.AddModelInstance("palm_arm")
    point = SpatialInertia(0.5, np.zeros(3), UnitInertia.SolidSphere(0.02))
    carriage = plant.AddRigidBody("carriage", arm, point)
    palm = plant.AddRigidBody("palm", arm, SpatialInertia(1.0, np.zeros(3),
                                                          UnitInertia.SolidSphere(0.02)))
    jx = plant.AddJoint(PrismaticJoint("x", plant.world_frame(), carriage.body_frame(),
                                       [1.0, 0.0, 0.0], damping=0.0))
    jz = plant.AddJoint(PrismaticJoint("z", carriage.body_frame(), palm.body_frame(),
                                       [0.0, 0.0, 1.0], damping=0.0))
    for joint in (jx, jz):
        actuator = plant.AddJointActuator(joint.name(), joint)
        actuator.set_controller_gains(PdControllerGains(p=4e4, d=600.0))
    if palm_radius is not None:
        plant.RegisterCollisionGeometry(palm, RigidTransform(), Sphere(palm_radius), "palm",
                                        contact())
    # the grasp frame 0.1 m above the palm's origin, pointing down (like the hand's)
    R = RotationMatrix.MakeXRotation(np.pi)
    X_PalmGrasp = RigidTransform(R, [0.0, 0.0, 0.1])
    grasp = plant.AddFrame(FixedOffsetFrame("grasp", palm.body_frame(), X_PalmGrasp))
    welds = declare_grasp_welds(plant, palm, X_PalmGrasp, R, {"block_1": block})
    plant.Finalize()
    (t, x, z) = np.asarray(waypoints, float).T
    zp = z - 0.1          # the palm's origin is 0.1 m under its grasp frame
    q = np.vstack([x, zp])
    if len(t) == 1:
        t, q = np.r_[t, t + 1.0], np.column_stack([q, q])
    path = PiecewisePolynomial.FirstOrderHold(t, q)
    desired = builder.AddSystem(TrajectorySource(path, output_derivative_order=1))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(arm))
    source = builder.AddNamedSystem("source", FakeSource(schedule))
    diagram = builder.Build()
    robot = MonitoredRobot("left", source, grasp, welds, arm, np.array(q_lower),
                           np.array(q_upper))
    monitor = GraspMonitor(plant, [robot], {"block_1": block})
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(root), arm, q[:, 0])
    monitor.initialize(root)
    simulator.set_monitor(monitor)
    simulator.Initialize()
    return Cell(simulator, plant, monitor, block, welds["block_1"], grasp)


# the palm's grasp point comes down over the block (from 8 cm), closes, lifts it, carries
# it 10 cm and puts it down; the fingers close over [0.9, 1.1] and open at 2.8
PICK_AND_PLACE = [(0.0, 0.0, BLOCK_Z + 0.08), (0.8, 0.0, BLOCK_Z), (1.2, 0.0, BLOCK_Z),
                  (1.6, 0.0, BLOCK_Z + 0.06), (2.0, 0.1, BLOCK_Z + 0.06),
                  (2.6, 0.1, BLOCK_Z + 0.001), (4.0, 0.1, BLOCK_Z + 0.001)]


def test_declare_grasp_welds_returns_one_weld_per_object():
    cell = build([(0.0, 0.0, 0.2)], grasping(close_from=None))
    assert cell.plant.num_constraints() == 1
    assert cell.weld in cell.plant.GetConstraintIds()


def test_welds_inactive_after_initialize():
    cell = build([(0.0, 0.0, 0.2)], grasping(close_from=None))
    assert not cell.weld_on()
    cell.simulator.AdvanceTo(0.3)
    assert cell.monitor.fault is None and not cell.weld_on()
    np.testing.assert_allclose(cell.block_position(), (0, 0, BLOCK_Z), atol=2e-3)


def test_pick_lift_and_place():
    cell = build(PICK_AND_PLACE, grasping(close_from=0.9, closed_at=1.1, open_at=2.8))
    sim = cell.simulator
    sim.AdvanceTo(1.05)        # closing, not closed yet
    assert not cell.weld_on() and cell.monitor.fault is None
    np.testing.assert_allclose(cell.palm_position(), (0, 0, BLOCK_Z), atol=2e-3)
    sim.AdvanceTo(1.15)        # closure >= close_at (0.95) and holding: welded
    assert cell.weld_on() and cell.monitor.fault is None
    ((robot, obj, t, offset),) = cell.monitor.grasp_offsets
    assert (robot, obj) == ("left", "block_1") and 1.09 <= t <= 1.11 and offset < 3e-3
    sim.AdvanceTo(1.7)
    assert cell.block_position()[2] - BLOCK_Z > 0.02          # lifted with the palm
    np.testing.assert_allclose(cell.block_position(), cell.palm_position(), atol=5e-3)
    sim.AdvanceTo(2.7)         # carried and put down, still held
    assert cell.weld_on() and cell.monitor.fault is None
    np.testing.assert_allclose(cell.block_position()[:2], (0.1, 0.0), atol=5e-3)
    sim.AdvanceTo(2.85)        # holding ended: released where it is
    assert not cell.weld_on() and cell.monitor.fault is None
    put = cell.block_position().copy()
    sim.AdvanceTo(4.0)
    assert cell.monitor.fault is None and sim.get_context().get_time() == pytest.approx(4.0)
    np.testing.assert_allclose(cell.block_position(), put, atol=2e-3)
    np.testing.assert_allclose(cell.block_position(), (0.1, 0.0, BLOCK_Z), atol=5e-3)


def test_missed_grasp_stops_the_simulation():
    # the grasp point 3 cm to the side of the block's when the fingers close
    cell = build([(0.0, 0.03, BLOCK_Z)], grasping(close_from=0.3, closed_at=0.5))
    status = cell.simulator.AdvanceTo(2.0)
    assert status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition
    assert "missed grasp" in status.message()
    fault = cell.monitor.fault
    assert isinstance(fault, Fault)
    assert (fault.what, fault.object) == ("missed grasp", "block_1")
    assert "3.0 cm" in fault.detail and "left" in fault.detail
    t = cell.simulator.get_context().get_time()
    assert t < 2.0 and fault.t == pytest.approx(t)
    # closure reaches close_at = 0.95 at t = 0.49; the monitor runs after every 0.01 s step
    assert 0.48 <= t <= 0.51
    assert not cell.weld_on()
    assert "missed grasp (block_1) at t=" in fault.message()
    # the fault is sticky: a later AdvanceTo stops at once
    cell.simulator.AdvanceTo(3.0)
    assert cell.simulator.get_context().get_time() == pytest.approx(t, abs=0.011)


def test_holding_without_closing_does_not_weld():
    """The status says holding but the closure stays under close_at: no weld, no fault."""
    def schedule(t):
        return RobotStatus(1, RUNNING, "take_down", "block_1", holding="block_1",
                           closure=0.9)
    cell = build([(0.0, 0.03, BLOCK_Z)], schedule)
    cell.simulator.AdvanceTo(0.5)
    assert cell.monitor.fault is None and not cell.weld_on()


def test_object_moved_when_pushed_without_being_held():
    # a 2 cm sphere on the palm slides along the table into the block
    cell = build([(0.0, -0.10, BLOCK_Z), (1.0, 0.06, BLOCK_Z), (2.0, 0.06, BLOCK_Z)],
                 grasping(close_from=None), palm_radius=0.02)
    cell.simulator.AdvanceTo(2.0)
    fault = cell.monitor.fault
    assert fault is not None and (fault.what, fault.object) == ("object moved", "block_1")
    t = cell.simulator.get_context().get_time()
    assert 0.5 < t < 1.0 and fault.t == pytest.approx(t)
    moved = np.linalg.norm(cell.block_position() - (0, 0, BLOCK_Z))
    assert 0.015 < moved < 0.03     # caught just after it moved 1.5 cm


def test_planning_failed():
    reason = "take_down: planning failed at t=0.00 s: block_1 is not visible"
    cell = build([(0.0, 0.0, 0.2)], grasping(close_from=None, state=FAILED, reason=reason))
    cell.simulator.AdvanceTo(1.0)
    fault = cell.monitor.fault
    assert (fault.what, fault.object, fault.detail) == ("planning failed", "block_1", reason)
    # the monitor runs at Initialize already (the fault is at t = 0); the Simulator
    # still takes (at most) one step before it stops
    assert fault.t == 0.0
    assert cell.simulator.get_context().get_time() <= 0.01 + 1e-12


def test_joint_limit():
    # joint 1 (x) may go to 0.05 (+ the monitor's 1 cm margin); the palm goes to 0.2
    cell = build([(0.0, 0.0, 0.2), (1.0, 0.2, 0.2)], grasping(close_from=None),
                 q_lower=(-0.05, -1.0), q_upper=(0.05, 1.0))
    cell.simulator.AdvanceTo(1.0)
    fault = cell.monitor.fault
    assert fault is not None and (fault.what, fault.object) == ("joint limit", "left")
    assert fault.detail.startswith("arm joint 1 at 0.06")
    t = cell.simulator.get_context().get_time()
    assert 0.28 <= t <= 0.33    # x = 0.2 t passes 0.06 at 0.3 s (PD lag a step or so)


def test_joint_limit_lower_and_second_joint():
    cell = build([(0.0, 0.0, 0.2), (1.0, 0.0, 0.0)], grasping(close_from=None),
                 q_lower=(-1.0, 0.0), q_upper=(1.0, 1.0))
    cell.simulator.AdvanceTo(1.0)
    fault = cell.monitor.fault
    assert fault is not None and fault.what == "joint limit"
    assert fault.detail.startswith("arm joint 2 at -0.01")

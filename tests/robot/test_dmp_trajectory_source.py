"""``DmpTrajectorySource`` on the real robot cell's left arm (esec_drake.robot.dmp_trajectory_source):
a planned action within the arm's velocity limits, a failed plan (an object not seen) and
an idle source. The cell is built once (config 1); no simulation of the cell."""
import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from esec_drake.diagrams.robot_cell import build_robot_cell, load_scenario, robot_model
from esec_drake.perception.observations import OBJECT, ObjectObservations
from esec_drake.robot.action_plans import OBJECT_SIZES, OPEN_APERTURE, MotionParams, RobotPlan
from esec_drake.robot.commands import DONE, FAILED, IDLE, RUNNING, RobotCommand
from esec_drake.robot.dmp_trajectory_source import DmpTrajectorySource


@dataclasses.dataclass
class Setup:
    scenario: object
    cell: object
    q_home: np.ndarray
    observations: ObjectObservations
    model: object        # a robot model of the left arm of our own


@pytest.fixture(scope="module")
def setup():
    scenario = load_scenario()
    cell = build_robot_cell(scenario, "1", "left", {}, predict=False)
    plant = cell.plant
    context = plant.CreateDefaultContext()
    robot = cell.robots["left"]
    q_home = plant.GetPositions(context, robot.arm)
    names = tuple(cell.object_bodies)
    boxes = []
    for name, body in cell.object_bodies.items():   # what a perfect camera would see
        p = plant.EvalBodyPoseInWorld(context, body).translation()
        half = 0.5 * np.array(OBJECT_SIZES[name.split("_")[0]])
        boxes.append(np.r_[p - half, p + half])
    observations = ObjectObservations(0.0, 0, names, (OBJECT,) * len(names), np.array(boxes),
                                      np.ones(len(names), bool), np.zeros(len(names), bool))
    model = robot_model(plant, robot.arm, robot.hand, context)
    return Setup(scenario, cell, q_home, observations, model)


def command(setup, action="take_down", serial=1):
    return RobotCommand(serial, action, setup.scenario.targets("1", action))


def hidden(observations, name):
    """The same frame with ``name`` not visible (its box NaN)."""
    boxes = observations.boxes.copy()
    i = observations.index(name)
    boxes[i] = np.nan
    visible = observations.visible.copy()
    visible[i] = False
    return dataclasses.replace(observations, boxes=boxes, visible=visible)


def check_velocity_limits(plan: RobotPlan, v_max):
    dt = np.diff(plan.times)
    keep = dt > 0          # (the close phase repeats a time: tests/robot/test_action_plans.py)
    v = np.diff(plan.q, axis=0)[keep] / dt[keep][:, None]
    ratio = np.abs(v).max(axis=0) / v_max
    assert ratio.max() <= 1.02, ratio
    assert (np.abs(plan.v).max(axis=0) / v_max).max() <= 1.02
    return ratio


@pytest.fixture(scope="module")
def take_down_plan(setup):
    source = setup.cell.robots["left"].source
    return source.plan(command(setup), setup.observations, setup.q_home)


def test_take_down_plan_from_home(setup, take_down_plan):
    plan = take_down_plan
    assert isinstance(plan, RobotPlan)
    assert (plan.action, plan.object) == ("take_down", "block_1")
    np.testing.assert_allclose(plan.q[0], setup.q_home, atol=1e-12)
    # the hand goes back to its start pose (the arm's joints need not: IK follows the
    # redundancy, joint 1 ends ~0.08 rad off home)
    context = setup.model.CreateDefaultContext()
    frame = setup.model.GetFrameByName("grasp")
    poses = []
    for q in (setup.q_home, plan.q[-1]):
        setup.model.SetPositions(context, q)
        poses.append(frame.CalcPoseInWorld(context))
    np.testing.assert_allclose(poses[1].translation(), poses[0].translation(), atol=2e-3)
    turn = poses[1].rotation().InvertAndCompose(poses[0].rotation()).ToAngleAxis().angle()
    assert turn < 2e-2      # IK's tolerances: 1 mm, 0.01 rad per pose
    spot = load_scenario().targets("1", "take_down").to   # the table spot of the scenario
    np.testing.assert_allclose(plan.goal, (*spot, 0.025), atol=1e-9)
    assert [k for k, *_ in plan.phases] == ["move", "close", "move", "open", "move"]
    assert np.all(np.diff(plan.times) >= 0) and plan.duration > 10.0
    check_velocity_limits(plan, setup.model.GetVelocityUpperLimits())


def test_hand_follows_the_planned_grasp_frame_path(setup, take_down_plan):
    """The arm's joint path puts the grasp frame on the object's grasp point when the
    approach ends and at the goal when the fingers open."""
    plan = take_down_plan
    context = setup.model.CreateDefaultContext()
    frame = setup.model.GetFrameByName("grasp")

    def hand_at(t):
        q = np.array([np.interp(t, plan.times, plan.q[:, i]) for i in range(7)])
        setup.model.SetPositions(context, q)
        return frame.CalcPoseInWorld(context).translation()

    np.testing.assert_allclose(hand_at(plan.phase_end("move", "approach")),
                               plan.start_centre, atol=2e-3)    # block grasp offset is 0
    np.testing.assert_allclose(hand_at(plan.phase_start("open")), plan.goal, atol=2e-3)


def test_fast_plan_within_velocity_limits(setup):
    """Motion timing fast enough that the joint limits, not the average speed, decide."""
    source = DmpTrajectorySource(setup.model, 0.0, setup.q_home,
                                 MotionParams(average_speed=3.0, min_piece_seconds=0.05))
    plan = source.plan(command(setup), setup.observations, setup.q_home)
    ratio = check_velocity_limits(plan, setup.model.GetVelocityUpperLimits())
    assert ratio.max() > 0.5        # the limits matter here
    np.testing.assert_allclose(plan.q[0], setup.q_home, atol=1e-12)


def test_plan_raises_for_an_object_not_seen(setup):
    source = setup.cell.robots["left"].source
    with pytest.raises(ValueError, match="block_1 is not visible"):
        source.plan(command(setup), hidden(setup.observations, "block_1"), setup.q_home)


def standalone(setup, cmd, observations, params=MotionParams()):
    """A source of our own in its own Simulator, with fixed inputs (arm at home, at rest)."""
    source = DmpTrajectorySource(setup.model, 0.0, setup.q_home, params)
    simulator = Simulator(source)
    context = simulator.get_mutable_context()
    source.GetInputPort("command").FixValue(context, cmd)
    source.GetInputPort("observations").FixValue(context, observations)
    source.GetInputPort("arm_state").FixValue(context, np.r_[setup.q_home, np.zeros(7)])
    return source, simulator, context


def test_object_not_visible_fails_the_action(setup):
    source, simulator, context = standalone(
        setup, command(setup), hidden(setup.observations, "block_1"))
    simulator.AdvanceTo(0.1)
    status = source.GetOutputPort("status").Eval(context)
    assert status.state == FAILED and status.serial == 1
    assert status.object == "block_1" and "block_1" in status.reason
    assert "not visible" in status.reason and status.reason.startswith("take_down: planning failed")
    assert status.holding == "" and status.closure == 0.0
    # the arm holds still where it was, the hand stays open
    np.testing.assert_array_equal(source.GetOutputPort("arm_desired_state").Eval(context),
                                  np.r_[setup.q_home, np.zeros(7)])
    np.testing.assert_array_equal(source.GetOutputPort("hand_command").Eval(context),
                                  [OPEN_APERTURE, 0.0])
    # it does not retry the same serial
    assert source.playback(context).serial == 1 and source.playback(context).plan is None
    simulator.AdvanceTo(0.2)
    assert source.GetOutputPort("status").Eval(context).state == FAILED


def test_object_not_perceived_at_all_fails_the_action(setup):
    obs = setup.observations
    keep = [i for i, n in enumerate(obs.names) if n != "box_2"]
    without = ObjectObservations(0.0, 0, tuple(obs.names[i] for i in keep),
                                 tuple(obs.kinds[i] for i in keep), obs.boxes[keep],
                                 obs.visible[keep], obs.destroyed[keep])
    source, simulator, context = standalone(setup, command(setup, "put_on_top"), without)
    simulator.AdvanceTo(0.05)
    status = source.GetOutputPort("status").Eval(context)
    assert status.state == FAILED and "box_2" in status.reason


def test_idle_source_holds_home_with_the_hand_open(setup):
    source, simulator, context = standalone(setup, RobotCommand(), setup.observations)
    simulator.AdvanceTo(0.2)
    np.testing.assert_array_equal(source.GetOutputPort("arm_desired_state").Eval(context),
                                  np.r_[setup.q_home, np.zeros(7)])
    np.testing.assert_array_equal(source.GetOutputPort("hand_command").Eval(context),
                                  [OPEN_APERTURE, 0.0])
    status = source.GetOutputPort("status").Eval(context)
    assert status.state == IDLE and status.serial == 0
    assert source.playback(context).plan is None


def test_running_then_done(setup):
    """A fast plan played back: running (with its phases in sim time), the hand closing
    and holding in between, done at its end with the arm held at the plan's last q."""
    params = MotionParams(average_speed=3.0, min_piece_seconds=0.05, open_seconds=0.3,
                          close_seconds=0.3)
    source, simulator, context = standalone(setup, command(setup), setup.observations, params)
    simulator.AdvanceTo(0.01)
    status = source.GetOutputPort("status").Eval(context)
    plan = source.playback(context).plan
    assert status.state == RUNNING and plan is not None and status.start == 0.0
    assert status.end == pytest.approx(plan.duration)
    assert status.goal == pytest.approx(tuple(plan.goal))
    assert [p[:2] for p in status.phases] == [p[:2] for p in plan.phases]
    held = 0.5 * (max(plan.phase_end("close"), plan.phase_end("move", "approach"))
                  + plan.phase_start("open"))
    simulator.AdvanceTo(held)
    status = source.GetOutputPort("status").Eval(context)
    assert status.holding == "block_1" and status.closure == pytest.approx(1.0)
    desired = source.GetOutputPort("arm_desired_state").Eval(context)
    np.testing.assert_allclose(desired[:7], [np.interp(held, plan.times, plan.q[:, i])
                                             for i in range(7)], atol=1e-12)
    simulator.AdvanceTo(plan.duration + 0.1)
    status = source.GetOutputPort("status").Eval(context)
    assert status.state == DONE and status.holding == "" and status.closure == 0.0
    np.testing.assert_allclose(source.GetOutputPort("arm_desired_state").Eval(context),
                               np.r_[plan.q[-1], np.zeros(7)])
    np.testing.assert_array_equal(source.GetOutputPort("hand_command").Eval(context),
                                  [OPEN_APERTURE, 0.0])

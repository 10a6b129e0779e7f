"""``DmpTrajectorySource``: one arm's action, from a command to a joint trajectory.

When a command with a new serial arrives, the System plans the whole action at once
(numpy core: esec_drake.robot.action_plans): it reads the perceived object boxes, replays the
approach, action and leave DMPs (canonical and transformation systems integrated from
the hand's present pose to goals taken from those boxes), turns every path piece into a
joint path with Drake IK and times it with toppra (esec_drake.robot.joint_path). The plan, with
the DMP rollouts it came from, is the System's abstract state; the outputs play it back:
the arm's desired state (for the plant's PD actuators), the hand command (aperture and
its rate) and a RobotStatus. The whole path has to exist before toppra can
time it, which is why the DMPs are integrated at the command rather than step by step.

A plan that cannot be made (an object not seen, IK failing) ends the action at once with
state "failed" and the reason; the arm then holds still.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import BasicVector, LeafSystem

from esec_drake.perception.observations import ObjectObservations
from esec_drake.robot.action_plans import (
    OPEN_APERTURE,
    MotionParams,
    RobotPlan,
    plan_cartesian,
    time_plan,
)
from esec_drake.robot.commands import DONE, FAILED, RUNNING, RobotCommand, RobotStatus
from esec_drake.robot.joint_path import IkFailure, solve_joint_path, time_joint_path

CLOCK_ACCELERATION = 20.0  # 1/s: the DMP clock reaches its rate in 1/20 s from rest


def hand_down(heading: float) -> RollPitchYaw:
    """The grasp frame's orientation: pointing down (z), its x axis pointing back to the
    robot (the arm's home pose points it so: the thumb, on the palm's -x side, is the
    finger far from the robot)."""
    return RollPitchYaw(0.0, np.pi, heading)


@dataclass(frozen=True)
class ArmPlayback:
    """The System's state: the command it last took, when, and the plan (None when
    idle or failed); ``hold`` is where the arm stays without a plan."""

    serial: int
    start: float
    plan: RobotPlan | None
    hold: np.ndarray
    status: RobotStatus

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self


class DmpTrajectorySource(LeafSystem):
    """Plans and plays one arm's actions.

    .. pydrake_system::

        name: DmpTrajectorySource
        input_ports:
        - command
        - observations
        - arm_state
        output_ports:
        - arm_desired_state
        - hand_command
        - status
    """

    def __init__(self, robot_model, heading: float, q_home,
                 params: MotionParams = MotionParams(), update_rate: float = 30.0):
        """
        Args:
            robot_model: the robot as its controller knows it, a finalized
                MultibodyPlant whose only positions are the arm's and which has a
                ``grasp`` frame (diagrams.robot_cell.robot_model); IK and the hand's
                forward kinematics run on a private context of it.
            heading: yaw (rad) of the robot: the direction it faces.
            q_home: the arm's starting joint positions (held until the first command).
            params: the motion timing.
            update_rate: Hz at which commands are looked at.
        """
        super().__init__()
        self._plant = robot_model
        self._arm = robot_model.GetModelInstanceByName("iiwa14")
        self._frame = robot_model.GetFrameByName("grasp")
        self._heading = float(heading)
        self._params = params
        self._ik_context = robot_model.CreateDefaultContext()
        self._R = hand_down(heading)
        nq = robot_model.num_positions()
        self._nq = nq
        self._vel = robot_model.GetVelocityUpperLimits()
        self._acc = robot_model.GetAccelerationUpperLimits()
        q_home = np.asarray(q_home, float)
        self.DeclareAbstractInputPort("command", AbstractValue.Make(RobotCommand()))
        self.DeclareAbstractInputPort("observations",
                                      AbstractValue.Make(ObjectObservations.nothing_seen()))
        self.DeclareVectorInputPort("arm_state", 2 * nq)
        self._state = self.DeclareAbstractState(AbstractValue.Make(
            ArmPlayback(0, 0.0, None, q_home, RobotStatus())))
        self.DeclareVectorOutputPort("arm_desired_state", 2 * nq, self._CalcDesired,
                                     prerequisites_of_calc={self.all_state_ticket(),
                                                            self.time_ticket()})
        self.DeclareVectorOutputPort("hand_command", 2, self._CalcHand,
                                     prerequisites_of_calc={self.all_state_ticket(),
                                                            self.time_ticket()})
        self.DeclareAbstractOutputPort("status", lambda: AbstractValue.Make(RobotStatus()),
                                       self._CalcStatus,
                                       prerequisites_of_calc={self.all_state_ticket(),
                                                              self.time_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / update_rate, 0.0, self._Update)

    # --- planning --------------------------------------------------------------------

    def playback(self, context) -> ArmPlayback:
        return context.get_abstract_state(self._state).get_value()

    def _hand_position(self, q_arm) -> np.ndarray:
        self._plant.SetPositions(self._ik_context, q_arm)
        return self._frame.CalcPoseInWorld(self._ik_context).translation()

    def _solve_ik(self, points, q_seed):
        targets = [RigidTransform(self._R, p) for p in points]
        return solve_joint_path(self._plant, self._frame, targets, q_seed, self._arm,
                                plant_context=self._ik_context)

    def _time_path(self, q_path, clock, duration):
        """toppra over the DMP's clock: the clock is timed as one more coordinate whose
        speed limit makes the piece last ``duration`` where the joints allow (toppra
        then follows the DMP's own time course, scaled), slower where they do not."""
        s = np.asarray(clock, float) - clock[0]
        rate = s[-1] / duration
        return time_joint_path(np.column_stack([q_path, s]), np.append(self._vel, rate),
                               np.append(self._acc, CLOCK_ACCELERATION * rate),
                               path_parameter=s)

    def plan(self, command: RobotCommand, observations: ObjectObservations, q_arm) -> RobotPlan:
        """The timed plan of ``command`` from arm positions ``q_arm`` (raises ValueError
        or IkFailure when it cannot be made)."""
        boxes = {n: observations.boxes[i] for i, n in enumerate(observations.names)}
        cartesian = plan_cartesian(command.action, command.targets, boxes,
                                   self._hand_position(q_arm), self._heading, self._params)
        return time_plan(cartesian, self._solve_ik, self._time_path, q_arm, self._params)

    def _Update(self, context, state):
        current = self.playback(context)
        t = context.get_time()
        command = self.get_input_port(0).Eval(context)
        if command.serial == current.serial or command.serial == 0:
            if current.plan is not None and t >= current.start + current.plan.duration:
                done = replace(current.status, state=DONE, holding="", closure=0.0)
                state.get_mutable_abstract_state(self._state).set_value(
                    ArmPlayback(current.serial, current.start, None, current.plan.q[-1], done))
            return
        q_arm = self.get_input_port(2).Eval(context)[:self._nq]
        status = RobotStatus(command.serial, RUNNING, command.action,
                             command.targets.object, start=t)
        try:
            plan = self.plan(command, self.get_input_port(1).Eval(context), q_arm)
        except (ValueError, IkFailure) as failure:
            failed = replace(status, state=FAILED, end=t,
                             reason=f"{command.action}: planning failed at t={t:.2f} s: {failure}")
            state.get_mutable_abstract_state(self._state).set_value(
                ArmPlayback(command.serial, t, None, current.hold, failed))
            return
        status = replace(status, end=t + plan.duration, goal=tuple(plan.goal),
                         phases=tuple((k, m, t + a, t + b) for k, m, a, b in plan.phases))
        state.get_mutable_abstract_state(self._state).set_value(
            ArmPlayback(command.serial, t, plan, plan.q[-1], status))

    # --- playback --------------------------------------------------------------------

    def _sample(self, playback: ArmPlayback, t: float):
        # called at every plant step: one search, then all joints at once (linear
        # interpolation between the plan's samples, held at its ends)
        plan = playback.plan
        s = t - playback.start
        if s >= plan.duration:
            return plan.q[-1].copy(), np.zeros(self._nq)
        if s <= plan.times[0]:
            return plan.q[0].copy(), plan.v[0].copy()
        k = int(np.searchsorted(plan.times, s, side="right")) - 1
        w = (s - plan.times[k]) / (plan.times[k + 1] - plan.times[k])
        return ((1 - w) * plan.q[k] + w * plan.q[k + 1],
                (1 - w) * plan.v[k] + w * plan.v[k + 1])

    def _CalcDesired(self, context, output: BasicVector):
        playback = self.playback(context)
        if playback.plan is None:
            output.SetFromVector(np.concatenate([playback.hold, np.zeros(self._nq)]))
            return
        q, v = self._sample(playback, context.get_time())
        output.SetFromVector(np.concatenate([q, v]))

    def _CalcHand(self, context, output: BasicVector):
        playback = self.playback(context)
        if playback.plan is None:
            output.SetFromVector([OPEN_APERTURE, 0.0])
            return
        output.SetFromVector(playback.plan.aperture(context.get_time() - playback.start))

    def _CalcStatus(self, context, output):
        playback = self.playback(context)
        status = playback.status
        if playback.plan is not None and status.state == RUNNING:
            s = context.get_time() - playback.start
            c = playback.plan.closure(s)
            holding = playback.plan.object if playback.plan.holds(s) else ""
            status = replace(status, closure=c, holding=holding)
        output.set_value(status)

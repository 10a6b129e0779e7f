"""From a Cartesian hand path to a timed joint trajectory for one arm: inverse kinematics
pose by pose, then time-optimal timing with toppra within the arm's velocity and
acceleration limits, optionally slowed down to a requested duration.

The robot cell's actions are Cartesian hand paths (a DMP rollout: 100-200 poses of the
hand's ``grasp`` frame). An arm can only follow them as a joint trajectory that starts
and ends at rest and never exceeds its joint limits, so:

1. ``solve_joint_path`` solves Drake ``InverseKinematics`` for every pose, for the arm's
   own joints only; every other position of the plant (the other arm, the fingers, free
   objects) is held at its value in a given context. Each solve starts from the previous
   solution and is pulled towards it by a cost ||q - q_prev||^2, so the samples form one
   continuous branch of the arm's redundancy; a jump between consecutive samples, an
   infeasible pose or a solution outside the tolerances raises ``IkFailure`` naming the
   sample.
2. ``time_joint_path`` fits a cubic spline through the joint samples over a path
   parameter s (cumulative joint-space distance, or a supplied one such as the hand's
   Cartesian arc length) and asks toppra (TOPPRA, ``ParametrizeConstAccel``: constant
   path acceleration between grid points, which keeps the joint accelerations within
   their limits; toppra's default spline parametrizer overshoots them by ~10 %) for the
   fastest rest-to-rest timing. A longer requested duration slows the whole motion
   down uniformly (t -> k t: velocities / k, accelerations / k^2), so the limits still
   hold and the average speed is the one the caller chose (the paper scales durations in
   proportion to path length, for a constant average speed:
   ``esec_drake.robot.action_plans.MotionParams``).

Between toppra's grid points the constraints are not enforced; the limits are scaled by
``margin`` (0.98) before timing and the result is checked at the grid points and the
midpoints between them, slowing it down further if needed, so that densely sampled
velocities and accelerations stay within the true limits.

The spline passes through the IK samples; in between the hand leaves the Cartesian path
by an amount that shrinks as h^4 with the sample spacing (negligible at 100-200 samples
per action).
"""
from __future__ import annotations

import copy
import dataclasses
import logging
from typing import Sequence

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import ChooseBestSolver, IpoptSolver, MakeSolver, SnoptSolver, SolverOptions
from scipy.interpolate import CubicSpline

logging.getLogger("toppra").setLevel(logging.WARNING)   # it logs every solve at INFO

# A target's constraints are imposed at this fraction of the requested tolerances, so
# that the solver's own feasibility slack cannot push a solution past them; every
# solution is then checked against the full tolerances with forward kinematics.
_TIGHTEN = 0.95
# Consecutive joint samples closer than this (rad, max-norm) are one sample.
_SAME_SAMPLE = 1e-9


# ---------------------------------------------------------------- inverse kinematics

class IkFailure(RuntimeError):
    """Inverse kinematics failed for one pose of a hand path.

    ``index`` is the sample's index in the target list, ``X_WF`` its target pose
    (RigidTransform, world frame) and ``reason`` says why: "infeasible ..." (the solver
    found no solution: unreachable, or out of the joint limits), "tolerance ..." (the
    solution misses the pose by more than the tolerances) or "discontinuous ..." (the
    solution jumps away from the previous sample's).
    """

    def __init__(self, index: int, X_WF: RigidTransform, reason: str):
        self.index = index
        self.X_WF = X_WF
        self.reason = reason
        p = np.round(X_WF.translation(), 4).tolist()
        super().__init__(f"IK failed at sample {index} (target p_WF = {p}): {reason}")

    def __reduce__(self):
        return IkFailure, (self.index, self.X_WF, self.reason)


@dataclasses.dataclass(frozen=True)
class ArmLimits:
    """One arm's joint limits from the plant (rad, rad/s, rad/s^2), in joint order."""
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def arm_position_indices(plant, arm_instance) -> np.ndarray:
    """Indices of the arm's positions within the plant's q."""
    all_q = np.arange(plant.num_positions(), dtype=float)
    return plant.GetPositionsFromArray(arm_instance, all_q).round().astype(int)


def arm_limits(plant, arm_instance) -> ArmLimits:
    """The arm's position, velocity and acceleration limits (symmetric velocity and
    acceleration limits are assumed; the upper ones are returned)."""
    q_index = arm_position_indices(plant, arm_instance)
    all_v = np.arange(plant.num_velocities(), dtype=float)
    v_index = plant.GetVelocitiesFromArray(arm_instance, all_v).round().astype(int)
    return ArmLimits(lower=plant.GetPositionLowerLimits()[q_index],
                     upper=plant.GetPositionUpperLimits()[q_index],
                     velocity=plant.GetVelocityUpperLimits()[v_index],
                     acceleration=plant.GetAccelerationUpperLimits()[v_index])


def _as_rigid_transform(X) -> RigidTransform:
    if isinstance(X, RigidTransform):
        return X
    X = np.asarray(X, dtype=float)
    if X.shape != (4, 4) or not np.all(np.isfinite(X)):
        raise ValueError(f"a target pose must be a RigidTransform or a finite 4x4 matrix, "
                         f"got shape {X.shape}")
    return RigidTransform(X)


def _rotation_error(R_WF: RotationMatrix, R_target: RotationMatrix, free_axis_F) -> float:
    """Angle (rad) between the frame's orientation and the target's; with a free axis,
    the angle between that axis as the frame has it and as the target has it."""
    if free_axis_F is None:
        return float(R_target.InvertAndCompose(R_WF).ToAngleAxis().angle())
    a, b = R_WF.multiply(free_axis_F), R_target.multiply(free_axis_F)
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


@dataclasses.dataclass(frozen=True, eq=False)
class _ArmIk:
    """What every pose's IK program of one path shares: the plant, a private context
    holding the fixed positions, the arm's position indices and bounds, the tolerances."""
    plant: object
    context: object
    frame: object
    q_full: np.ndarray            # the plant's positions; the arm's are the seed
    q_index: np.ndarray           # the arm's positions within q
    lower: np.ndarray
    upper: np.ndarray
    position_tolerance: float
    angle_tolerance: float
    free_axis_F: np.ndarray | None

    def program(self, X_WF: RigidTransform, q_previous: np.ndarray) -> InverseKinematics:
        plant, frame = self.plant, self.frame
        ik = InverseKinematics(plant, self.context, with_joint_limits=False)
        q = ik.q()
        prog = ik.get_mutable_prog()
        fixed = np.setdiff1d(np.arange(len(self.q_full)), self.q_index)
        if len(fixed):
            prog.AddBoundingBoxConstraint(self.q_full[fixed], self.q_full[fixed], q[fixed])
        prog.AddBoundingBoxConstraint(self.lower, self.upper, q[self.q_index])
        half_width = _TIGHTEN * self.position_tolerance / np.sqrt(3.0)   # box in the ball
        p = X_WF.translation()
        ik.AddPositionConstraint(frame, np.zeros(3), plant.world_frame(),
                                 p - half_width, p + half_width)
        if self.free_axis_F is None:
            ik.AddOrientationConstraint(plant.world_frame(), X_WF.rotation(), frame,
                                        RotationMatrix(), _TIGHTEN * self.angle_tolerance)
        else:
            ik.AddAngleBetweenVectorsConstraint(
                plant.world_frame(), X_WF.rotation().multiply(self.free_axis_F), frame,
                self.free_axis_F, 0.0, _TIGHTEN * self.angle_tolerance)
        prog.AddQuadraticErrorCost(np.eye(len(self.q_index)), q_previous, q[self.q_index])
        prog.SetInitialGuess(q, self.full(q_previous))
        return ik

    def full(self, q_arm: np.ndarray) -> np.ndarray:
        q = self.q_full.copy()
        q[self.q_index] = q_arm
        return q

    def miss(self, X_WF: RigidTransform, q_arm: np.ndarray) -> str | None:
        """Forward kinematics of a solution against the tolerances: None if within."""
        self.plant.SetPositions(self.context, self.full(q_arm))
        X_solved = self.plant.CalcRelativeTransform(self.context, self.plant.world_frame(),
                                                    self.frame)
        distance = float(np.linalg.norm(X_solved.translation() - X_WF.translation()))
        angle = _rotation_error(X_solved.rotation(), X_WF.rotation(), self.free_axis_F)
        if distance <= self.position_tolerance and angle <= self.angle_tolerance:
            return None
        return f"tolerance: solution is {distance:.2e} m and {angle:.2e} rad from the target"


def _arm_ik(plant, frame, q_seed, arm_instance, position_tolerance, angle_tolerance,
            plant_context, joint_margin, free_axis_F) -> _ArmIk:
    """Checks the inputs of ``solve_joint_path`` and sets up its programs."""
    if not (position_tolerance > 0 and angle_tolerance > 0):
        raise ValueError("position_tolerance and angle_tolerance must be > 0")
    q_index = arm_position_indices(plant, arm_instance)
    q_seed = np.asarray(q_seed, dtype=float)
    if q_seed.shape != q_index.shape or not np.all(np.isfinite(q_seed)):
        raise ValueError(f"q_seed must be {len(q_index)} finite arm positions, "
                         f"got shape {q_seed.shape}")
    arm_joints = [j for j in plant.GetJointIndices(arm_instance)
                  if plant.get_joint(j).num_positions() > 0]
    if frame.body().index() not in plant.GetBodiesKinematicallyAffectedBy(arm_joints):
        raise ValueError(f"frame {frame.name()} does not move with the arm's joints")
    if free_axis_F is not None:
        free_axis_F = np.asarray(free_axis_F, dtype=float)
        if free_axis_F.shape != (3,) or not np.isclose(np.linalg.norm(free_axis_F), 1.0):
            raise ValueError("free_axis_F must be a unit 3-vector")
    limits = arm_limits(plant, arm_instance)
    lower, upper = limits.lower + joint_margin, limits.upper - joint_margin
    if np.any(lower > upper):
        raise ValueError("joint_margin leaves no room within the joint limits")
    context = (plant_context if plant_context is not None
               else plant.CreateDefaultContext()).Clone()
    q_full = plant.GetPositions(context).copy()
    q_full[q_index] = q_seed
    plant.SetPositions(context, q_full)
    return _ArmIk(plant, context, frame, q_full, q_index, lower, upper,
                  float(position_tolerance), float(angle_tolerance), free_axis_F)


def _default_solver(prog):
    snopt = SnoptSolver()
    return snopt if snopt.available() and snopt.enabled() else MakeSolver(ChooseBestSolver(prog))


def _options_for(solver, solver_options):
    """The caller's options; for IPOPT, fixed variables as relaxed bounds unless the
    caller said otherwise: with its default (fixed variables made parameters) IPOPT
    crashes the process (segfault, "DTRSV parameter number 6") on the robot cell's
    plant, where all but the arm's 7 of 75 positions are fixed."""
    if solver.solver_id() != IpoptSolver.id():
        return solver_options
    options = copy.deepcopy(solver_options) if solver_options is not None else SolverOptions()
    if "fixed_variable_treatment" not in options.options.get("Ipopt", {}):
        options.SetOption(IpoptSolver.id(), "fixed_variable_treatment", "relax_bounds")
    return options


def solve_joint_path(plant, frame, X_WF_targets: Sequence, q_seed, arm_instance,
                     position_tolerance: float = 1e-3, angle_tolerance: float = 1e-2, *,
                     plant_context=None, joint_margin: float = 0.02,
                     max_joint_step: float = 0.3, seed_is_start: bool = False,
                     free_axis_F=None, solver=None, solver_options=None) -> np.ndarray:
    """Joint positions of ``arm_instance`` (N x n_arm, rad) that put ``frame`` at each of
    the N target poses ``X_WF_targets`` (RigidTransforms or 4x4 matrices, world frame).

    - The frame's origin lies within ``position_tolerance`` (m, Euclidean) of the
      target's, its orientation within ``angle_tolerance`` (rad) of the target's. With
      ``free_axis_F`` (a unit vector in the frame, e.g. [0, 0, 1]) the rotation about
      that axis is free: only the axis has to point where the target's does.
    - Only the arm's joints move, within their limits less ``joint_margin`` (rad); the
      plant's other positions keep their values in ``plant_context`` (default: the
      plant's default context), which is not modified.
    - The first solve starts from ``q_seed`` (the arm's positions, n_arm), each further
      one from the previous solution, every one with a cost ||q - q_previous||^2.
    - Consecutive solutions differ by at most ``max_joint_step`` (rad, per joint); with
      ``seed_is_start`` (the arm is at q_seed when the path begins) so does the first
      solution from q_seed.
    - ``solver``: a Drake solver instance; default SNOPT when the build has it, else
      the one ``ChooseBestSolver`` picks; ``solver_options`` (SolverOptions) go to it.
      SNOPT is ~10x faster than IPOPT here (and IPOPT needs its fixed variables as
      relaxed bounds, which is set unless the options say otherwise).

    Every position of the plant is a decision variable of each solve (the non-arm ones
    fixed by bounds), so a plant without free objects (e.g. a controller's plant with
    the arms and hands only) solves faster; any plant with the arm and frame works.

    Raises ``IkFailure`` (sample index, target, reason) and ``ValueError`` for bad input.
    """
    targets = [_as_rigid_transform(X) for X in X_WF_targets]
    if not targets:
        raise ValueError("no target poses")
    setup = _arm_ik(plant, frame, q_seed, arm_instance, position_tolerance,
                    angle_tolerance, plant_context, joint_margin, free_axis_F)
    names = plant.GetPositionNames(arm_instance, add_model_instance_prefix=False,
                                   always_add_suffix=False)
    path = np.empty((len(targets), len(setup.q_index)))
    q_previous = setup.q_full[setup.q_index]
    for k, X_WF in enumerate(targets):
        ik = setup.program(X_WF, q_previous)
        if solver is None:
            solver = _default_solver(ik.prog())
        if k == 0:
            solver_options = _options_for(solver, solver_options)
        result = solver.Solve(ik.prog(), None, solver_options)
        if not result.is_success():
            raise IkFailure(k, X_WF, f"infeasible: {solver.solver_id().name()} returned "
                                     f"{result.get_solution_result().name}")
        q_arm = result.GetSolution(ik.q())[setup.q_index]
        miss = setup.miss(X_WF, q_arm)
        if miss is not None:
            raise IkFailure(k, X_WF, miss)
        step = np.abs(q_arm - q_previous)
        if (k > 0 or seed_is_start) and step.max() > max_joint_step:
            j = int(step.argmax())
            before = f"sample {k - 1}" if k > 0 else "q_seed"
            raise IkFailure(k, X_WF, f"discontinuous: {names[j]} moves {step[j]:.3f} rad "
                                     f"from {before} (max {max_joint_step} rad)")
        path[k] = q_arm
        q_previous = q_arm
    return path


# ---------------------------------------------------------------- timing

class TimingFailure(RuntimeError):
    """toppra found no feasible timing for a joint path (should not happen for
    velocity and acceleration limits alone, rest to rest)."""


@dataclasses.dataclass(frozen=True, eq=False)
class TimedJointPath:
    """A rest-to-rest joint trajectory q(t), t in [0, duration] (rad, s).

    ``minimum_duration`` is the fastest timing within the limits, ``requested_duration``
    the caller's (None if none), ``stretched`` whether the motion was slowed down to it
    (False when the request was shorter than the minimum: then duration is the minimum).

    q(t) = p(s(t / scale)): p is the cubic spline through the joint samples over the
    path parameter s, s(tau) toppra's piecewise-quadratic (constant path acceleration)
    timing with grid times ``breaks``, path positions ``s_grid``, path velocities
    ``sd_grid`` and path accelerations ``sdd`` (one per grid interval); ``scale`` >= 1
    the uniform slow-down. A constant trajectory has ``spline`` None and holds ``q_rest``.
    """
    duration: float
    minimum_duration: float
    requested_duration: float | None
    stretched: bool
    scale: float
    q_rest: np.ndarray            # the start configuration (the only one if constant)
    spline: CubicSpline | None
    breaks: np.ndarray
    s_grid: np.ndarray
    sd_grid: np.ndarray
    sdd: np.ndarray

    def __post_init__(self):
        for array in (self.q_rest, self.breaks, self.s_grid, self.sd_grid, self.sdd):
            array.setflags(write=False)

    @property
    def num_joints(self) -> int:
        return len(self.q_rest)

    def _path_state(self, t):
        """(s, sd, sdd, t_clamped, inside) at times t (arrays), in unscaled time."""
        t = np.asarray(t, dtype=float)
        inside = (t >= 0.0) & (t <= self.duration)
        tau = np.clip(t, 0.0, self.duration) / self.scale
        i = np.clip(np.searchsorted(self.breaks, tau, side="right") - 1, 0, len(self.sdd) - 1)
        dtau = tau - self.breaks[i]
        s = self.s_grid[i] + self.sd_grid[i] * dtau + 0.5 * self.sdd[i] * dtau ** 2
        sd = self.sd_grid[i] + self.sdd[i] * dtau
        return np.clip(s, self.s_grid[0], self.s_grid[-1]), sd, self.sdd[i], inside

    def _evaluate(self, t, order: int) -> np.ndarray:
        t_array = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t_array)):
            raise ValueError("times must be finite")
        flat = t_array.reshape(-1)
        if self.spline is None:
            out = np.zeros((len(flat), self.num_joints))
            if order == 0:
                out[:] = self.q_rest
        else:
            s, sd, sdd, inside = self._path_state(flat)
            if order == 0:
                out = self.spline(s)
            elif order == 1:
                out = self.spline(s, 1) * (sd / self.scale)[:, None]
            else:
                out = (self.spline(s, 2) * (sd ** 2)[:, None]
                       + self.spline(s, 1) * sdd[:, None]) / self.scale ** 2
            if order > 0:
                out[~inside] = 0.0            # at rest before the start and after the end
        return out.reshape(t_array.shape + (self.num_joints,))

    def value(self, t) -> np.ndarray:
        """q(t): shape (n,) for a scalar t, (m, n) for m times; t is clamped to
        [0, duration]."""
        return self._evaluate(t, 0)

    def velocity(self, t) -> np.ndarray:
        """dq/dt(t), shaped like ``value``; zero outside [0, duration] (at rest)."""
        return self._evaluate(t, 1)

    def acceleration(self, t) -> np.ndarray:
        """d2q/dt2(t), shaped like ``value``; zero outside [0, duration] (at rest).
        Piecewise continuous: it jumps at the grid times (constant path acceleration)."""
        return self._evaluate(t, 2)


def _check_limits(name: str, limits, n: int) -> np.ndarray:
    limits = np.asarray(limits, dtype=float)
    if limits.shape != (n,) or not np.all(np.isfinite(limits)) or np.any(limits <= 0):
        raise ValueError(f"{name} must be {n} finite positive values, got {limits}")
    return limits


def _grid(q: np.ndarray, s: np.ndarray, max_grid_step: float, min_intervals: int):
    """toppra's grid: every spline knot, each knot interval split evenly into pieces of
    at most ``max_grid_step`` of joint-space distance, at least ``min_intervals`` in all."""
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    pieces = np.maximum(np.ceil(step / max_grid_step),
                        np.ceil(min_intervals / len(step))).astype(int)
    parts = [np.linspace(s[i], s[i + 1], pieces[i] + 1)[:-1] for i in range(len(step))]
    return np.concatenate(parts + [s[-1:]])


def _constant(q: np.ndarray, duration: float | None) -> TimedJointPath:
    d = 0.0 if duration is None else float(duration)
    return TimedJointPath(duration=d, minimum_duration=0.0, requested_duration=duration,
                          stretched=d > 0.0, scale=1.0, q_rest=q.copy(), spline=None,
                          breaks=np.zeros(1), s_grid=np.zeros(1), sd_grid=np.zeros(1),
                          sdd=np.zeros(0))


def time_joint_path(q_path, velocity_limits, acceleration_limits,
                    duration: float | None = None, margin: float = 0.98, *,
                    path_parameter=None, max_grid_step: float = 0.02,
                    min_intervals: int = 100) -> TimedJointPath:
    """Time a joint path (N x n samples, rad) rest to rest within the joint velocity
    and acceleration limits (n each, symmetric, rad/s and rad/s^2).

    The path is the cubic spline (not-a-knot) through the samples over
    ``path_parameter`` (N strictly increasing values, e.g. the hand's Cartesian arc
    length) or, by default, the cumulative joint-space distance. toppra times it with
    the limits times ``margin``; the result is checked at twice toppra's grid density
    and slowed down if it exceeds the full limits anywhere. A ``duration`` longer than
    the fastest one slows the whole motion down uniformly to it; a shorter one is not
    honoured (``stretched`` False, duration = minimum_duration).

    A single sample, or samples all equal, give a constant trajectory lasting
    ``duration`` (0 if None). Repeated consecutive samples are merged. Raises
    ``ValueError`` for bad input, ``TimingFailure`` if toppra fails.
    """
    q = np.asarray(q_path, dtype=float)
    if q.ndim != 2 or q.shape[0] < 1 or q.shape[1] < 1:
        raise ValueError(f"q_path must be N x n joint samples, got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("q_path has non-finite values")
    n = q.shape[1]
    v_max = _check_limits("velocity_limits", velocity_limits, n)
    a_max = _check_limits("acceleration_limits", acceleration_limits, n)
    if not 0.0 < margin <= 1.0:
        raise ValueError(f"margin must be in (0, 1], got {margin}")
    if duration is not None and not (np.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be finite and >= 0, got {duration}")
    if path_parameter is not None:
        path_parameter = np.asarray(path_parameter, dtype=float)
        if path_parameter.shape != (q.shape[0],) or not np.all(np.isfinite(path_parameter)):
            raise ValueError(f"path_parameter must be {q.shape[0]} finite values")

    keep = np.concatenate([[True], np.abs(np.diff(q, axis=0)).max(axis=1) > _SAME_SAMPLE])
    q = q[keep]
    if len(q) < 2:
        return _constant(q[0], duration)
    if path_parameter is None:
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    else:
        s = path_parameter[keep] - path_parameter[0]
        if np.any(np.diff(s) <= 0):
            raise ValueError("path_parameter must increase strictly wherever the joints "
                             "move (a hand rotating in place has no Cartesian arc length: "
                             "use the default joint-space parameter)")

    spline = CubicSpline(s, q, bc_type="not-a-knot")
    path = toppra.SplineInterpolator(s, q, bc_type="not-a-knot")
    gridpoints = _grid(q, s, max_grid_step, min_intervals)
    instance = toppra.algorithm.TOPPRA(
        [toppra.constraint.JointVelocityConstraint(margin * v_max),
         toppra.constraint.JointAccelerationConstraint(margin * a_max)],
        path, gridpoints=gridpoints, solver_wrapper="seidel",
        parametrizer="ParametrizeConstAccel")
    if instance.compute_trajectory(0.0, 0.0) is None:
        raise TimingFailure(f"toppra failed: {instance.problem_data.return_code}")
    s_grid = np.asarray(instance.problem_data.gridpoints, dtype=float)
    sd_grid = np.maximum(np.asarray(instance.problem_data.sd_vec, dtype=float), 0.0)
    sd_grid[0] = sd_grid[-1] = 0.0
    # ParametrizeConstAccel's own timing: constant path acceleration on each interval.
    ds = np.diff(s_grid)
    breaks = np.concatenate([[0.0], np.cumsum(2.0 * ds / (sd_grid[:-1] + sd_grid[1:]))])
    sdd = 0.5 * (sd_grid[1:] ** 2 - sd_grid[:-1] ** 2) / ds
    optimal = TimedJointPath(duration=float(breaks[-1]), minimum_duration=float(breaks[-1]),
                             requested_duration=duration, stretched=False, scale=1.0,
                             q_rest=q[0].copy(), spline=spline, breaks=breaks,
                             s_grid=s_grid, sd_grid=sd_grid, sdd=sdd)
    guard = _limit_ratio(optimal, v_max, a_max)
    minimum = optimal.duration * guard
    scale, stretched = guard, False
    if duration is not None and duration > minimum:
        scale, stretched = duration / optimal.duration, True
    return dataclasses.replace(optimal, duration=optimal.duration * scale,
                               minimum_duration=minimum, stretched=stretched, scale=scale)


def _limit_ratio(timed: TimedJointPath, v_max, a_max) -> float:
    """The slow-down (>= 1) that brings the trajectory within the limits at its grid
    times and midway between them (velocities scale by 1/k, accelerations by 1/k^2)."""
    t = np.concatenate([timed.breaks, 0.5 * (timed.breaks[1:] + timed.breaks[:-1])])
    velocity = np.abs(timed.velocity(t)).max(axis=0) / v_max
    acceleration = np.abs(timed.acceleration(t)).max(axis=0) / a_max
    return float(max(1.0, velocity.max(), np.sqrt(acceleration.max())))

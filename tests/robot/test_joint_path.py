"""Hand path -> joint path -> timed trajectory (esec_drake.robot.joint_path): toppra timing
within the iiwa14's limits on random smooth paths, and inverse kinematics on the robot
cell's left arm."""
import pathlib

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from esec_drake.resources import models_folder
from esec_drake.robot.joint_path import (
    IkFailure,
    TimedJointPath,
    arm_limits,
    solve_joint_path,
    time_joint_path,
)

MODELS = pathlib.Path(models_folder())
CELL = MODELS / "robot_cell" / "config1.dmd.yaml"
# The iiwa14's published joint limits (rad/s, rad/s^2), as in models/robot_cell/iiwa14.sdf.
V_MAX = np.radians([85, 85, 100, 75, 130, 135, 135])
A_MAX = np.array([8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72])


def smooth_path(seed: int, n: int = 150) -> np.ndarray:
    """n samples of a random smooth 7-joint path (a few sines, ~1-3 rad per joint)."""
    rng = np.random.default_rng(seed)
    u = np.linspace(0.0, 1.0, n)[:, None]
    amplitude, frequency, phase = rng.normal(0, 0.6, (3, 7)), rng.uniform(0.3, 1.5, (3, 7)), \
        rng.uniform(0, np.pi, (3, 7))
    return sum(amplitude[k] * np.sin(np.pi * frequency[k] * u + phase[k]) for k in range(3))


def dense(timed: TimedJointPath, n: int = 20001) -> np.ndarray:
    return np.linspace(0.0, timed.duration, n)


def peak_ratios(timed: TimedJointPath, t) -> tuple[float, float]:
    return (float((np.abs(timed.velocity(t)) / V_MAX).max()),
            float((np.abs(timed.acceleration(t)) / A_MAX).max()))


@pytest.fixture(scope="module")
def timed_paths():
    return [(q, time_joint_path(q, V_MAX, A_MAX)) for q in map(smooth_path, range(3))]


# ---------------------------------------------------------------- timing

def test_time_optimal_timing_respects_limits_densely(timed_paths):
    for q, timed in timed_paths:
        velocity, acceleration = peak_ratios(timed, dense(timed))
        assert velocity <= 1.01 and acceleration <= 1.01
        # time-optimal: some joint runs at (margin times) a limit
        assert max(velocity, acceleration) > 0.95
        assert not timed.stretched and timed.duration == timed.minimum_duration


def test_rest_to_rest_through_the_samples(timed_paths):
    for q, timed in timed_paths:
        np.testing.assert_allclose(timed.velocity([0.0, timed.duration]), 0.0, atol=1e-9)
        np.testing.assert_allclose(timed.value(0.0), q[0], atol=1e-12)
        np.testing.assert_allclose(timed.value(timed.duration), q[-1], atol=1e-9)
        # clamped outside, at rest
        np.testing.assert_allclose(timed.value([-1.0, timed.duration + 1.0]), q[[0, -1]],
                                   atol=1e-9)
        np.testing.assert_array_equal(timed.acceleration([-1.0, timed.duration + 1.0]), 0.0)


def test_shapes_are_vectorised(timed_paths):
    timed = timed_paths[0][1]
    assert timed.value(0.1).shape == (7,)
    assert timed.velocity(np.zeros(5)).shape == (5, 7)
    assert timed.acceleration(np.zeros((2, 3))).shape == (2, 3, 7)


def test_longer_duration_slows_down_uniformly_within_limits(timed_paths):
    q, optimal = timed_paths[1]
    requested = 2.5 * optimal.minimum_duration
    slow = time_joint_path(q, V_MAX, A_MAX, duration=requested)
    assert slow.stretched and slow.duration == pytest.approx(requested)
    assert slow.minimum_duration == pytest.approx(optimal.minimum_duration)
    np.testing.assert_allclose(slow.value(slow.duration), q[-1], atol=1e-9)
    velocity, acceleration = peak_ratios(slow, dense(slow))
    fast_velocity, fast_acceleration = peak_ratios(optimal, dense(optimal))
    assert velocity == pytest.approx(fast_velocity / 2.5, rel=1e-3)
    assert acceleration == pytest.approx(fast_acceleration / 2.5 ** 2, rel=1e-3)
    # the same motion, later: q_slow(k t) = q_fast(t)
    t = np.linspace(0.0, optimal.duration, 101)
    np.testing.assert_allclose(slow.value(2.5 * t), optimal.value(t), atol=1e-12)


def test_shorter_duration_keeps_the_fastest(timed_paths):
    q, optimal = timed_paths[2]
    hurried = time_joint_path(q, V_MAX, A_MAX, duration=0.5 * optimal.minimum_duration)
    assert not hurried.stretched
    assert hurried.duration == pytest.approx(optimal.minimum_duration)
    assert hurried.requested_duration == pytest.approx(0.5 * optimal.minimum_duration)


def test_straight_joint_move_is_the_trapezoid():
    """Joint 1 alone, 1 rad, rest to rest: accelerate, cruise at the (margin) velocity
    limit, decelerate: T = d / v + v / a."""
    q = np.zeros((2, 7))
    q[1, 0] = 1.0
    timed = time_joint_path(q, V_MAX, A_MAX, margin=0.98)
    v, a = 0.98 * V_MAX[0], 0.98 * A_MAX[0]
    assert timed.minimum_duration == pytest.approx(1.0 / v + v / a, rel=1e-3)
    np.testing.assert_allclose(timed.value(timed.duration / 2), [0.5, 0, 0, 0, 0, 0, 0],
                               atol=1e-9)


def test_cartesian_path_parameter():
    q = smooth_path(7, 60)
    s = np.cumsum(np.full(60, 0.01)) - 0.01            # e.g. hand arc length, m
    timed = time_joint_path(q, V_MAX, A_MAX, path_parameter=s)
    velocity, acceleration = peak_ratios(timed, dense(timed))
    assert velocity <= 1.01 and acceleration <= 1.01
    np.testing.assert_allclose(timed.value(timed.duration), q[-1], atol=1e-9)
    with pytest.raises(ValueError, match="increase"):
        time_joint_path(q, V_MAX, A_MAX, path_parameter=np.zeros(60))


def test_repeated_samples_are_merged():
    q = smooth_path(3, 40)
    q_repeated = np.repeat(q, 2, axis=0)
    a, b = time_joint_path(q, V_MAX, A_MAX), time_joint_path(q_repeated, V_MAX, A_MAX)
    assert b.duration == pytest.approx(a.duration)


@pytest.mark.parametrize("q", [np.full((1, 7), 0.3), np.full((20, 7), -0.2)])
def test_degenerate_path_is_constant(q):
    timed = time_joint_path(q, V_MAX, A_MAX, duration=2.0)
    assert timed.duration == 2.0 and timed.minimum_duration == 0.0
    np.testing.assert_array_equal(timed.value([0.0, 1.0, 5.0]), np.repeat(q[:1], 3, axis=0))
    np.testing.assert_array_equal(timed.velocity([0.0, 1.0]), 0.0)
    assert time_joint_path(q, V_MAX, A_MAX).duration == 0.0


@pytest.mark.parametrize("q, v, a", [
    (np.full((5, 7), np.nan), V_MAX, A_MAX),
    (np.zeros((5, 6)), V_MAX, A_MAX),
    (np.zeros(7), V_MAX, A_MAX),
    (np.zeros((0, 7)), V_MAX, A_MAX),
    (smooth_path(0, 10), V_MAX[:6], A_MAX),
    (smooth_path(0, 10), V_MAX, -A_MAX),
    (smooth_path(0, 10), V_MAX, np.full(7, np.inf)),
])
def test_bad_input_raises_value_error(q, v, a):
    with pytest.raises(ValueError):
        time_joint_path(q, v, a)


# ---------------------------------------------------------------- inverse kinematics

# The grasp frame pointing down as at the arms' home: +z (approach) along world -z, +x
# along world -x. (RotX(pi), the other "down", is the home yawed by pi: joint 7 turns.)
DOWN = RotationMatrix.MakeYRotation(np.pi)


@pytest.fixture(scope="module")
def cell():
    from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
    from pydrake.multibody.plant import MultibodyPlant
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.package_map().PopulateFromFolder(str(MODELS))
    ProcessModelDirectives(LoadModelDirectives(str(CELL)), plant, parser)
    plant.Finalize()
    arm = plant.GetModelInstanceByName("left_iiwa")
    frame = plant.GetFrameByName("grasp", plant.GetModelInstanceByName("left_hand"))
    context = plant.CreateDefaultContext()
    right = plant.GetModelInstanceByName("right_iiwa")
    plant.SetPositions(context, right, np.full(plant.num_positions(right), 0.2))
    return plant, arm, frame, context


def home(cell) -> np.ndarray:
    plant, arm, frame, context = cell
    return plant.GetPositions(context, arm)


def descent(n=30):
    """The grasp frame pointing down, in a straight line from 0.3 m above the table to
    0.1 m above it (the left arm's base is at (-0.6, 0, 0))."""
    start, end = np.array([-0.3, 0.0, 0.3]), np.array([0.1, 0.0, 0.1])
    return [RigidTransform(DOWN, start + u * (end - start)) for u in np.linspace(0, 1, n)]


def test_straight_descent_solves_continuously(cell):
    plant, arm, frame, context = cell
    targets = descent()
    q_before = plant.GetPositions(context).copy()
    q_path = solve_joint_path(plant, frame, targets, home(cell), arm, plant_context=context)
    assert q_path.shape == (30, 7)
    np.testing.assert_array_equal(plant.GetPositions(context), q_before)   # not modified
    limits = arm_limits(plant, arm)
    assert np.all(q_path >= limits.lower + 0.02 - 1e-9)
    assert np.all(q_path <= limits.upper - 0.02 + 1e-9)
    assert np.abs(np.diff(q_path, axis=0)).max() < 0.3
    check = context.Clone()
    for q, X in zip(q_path, targets):
        plant.SetPositions(check, arm, q)
        X_solved = plant.CalcRelativeTransform(check, plant.world_frame(), frame)
        assert np.linalg.norm(X_solved.translation() - X.translation()) <= 1e-3
        angle = X.rotation().InvertAndCompose(X_solved.rotation()).ToAngleAxis().angle()
        assert angle <= 1e-2
    # and timed within the arm's own limits, at 0.1 m/s along the 0.45 m descent
    length = np.linalg.norm(targets[-1].translation() - targets[0].translation())
    timed = time_joint_path(q_path, limits.velocity, limits.acceleration,
                            duration=length / 0.1)
    assert timed.stretched and timed.duration == pytest.approx(length / 0.1)
    t = dense(timed, 2001)
    assert np.all(np.abs(timed.velocity(t)) <= 1.01 * limits.velocity)
    assert np.all(np.abs(timed.acceleration(t)) <= 1.01 * limits.acceleration)


def test_unreachable_target_names_its_sample(cell):
    plant, arm, frame, context = cell
    targets = descent(10)
    targets[6] = RigidTransform(DOWN, [1.5, 0.0, 0.2])      # 2.1 m from the base
    with pytest.raises(IkFailure, match="sample 6") as failure:
        solve_joint_path(plant, frame, targets, home(cell), arm, plant_context=context)
    assert failure.value.index == 6
    assert failure.value.reason.startswith("infeasible")
    np.testing.assert_allclose(failure.value.X_WF.translation(), [1.5, 0.0, 0.2])


def test_frame_not_moved_by_the_arm_is_rejected(cell):
    plant, arm, frame, context = cell
    other_hand = plant.GetFrameByName("grasp", plant.GetModelInstanceByName("right_hand"))
    with pytest.raises(ValueError, match="does not move"):
        solve_joint_path(plant, other_hand, descent(3), home(cell), arm)


def test_jump_between_samples_is_discontinuous(cell):
    plant, arm, frame, context = cell
    targets = descent(10)
    with pytest.raises(IkFailure, match="discontinuous") as failure:
        solve_joint_path(plant, frame, targets, home(cell), arm, plant_context=context,
                         max_joint_step=1e-4)
    assert failure.value.index == 1


def test_free_rotation_about_the_approach_axis(cell):
    plant, arm, frame, context = cell
    twisted = [RigidTransform(DOWN.multiply(RotationMatrix.MakeZRotation(a)), X.translation())
               for X, a in zip(descent(10), np.linspace(0, 1.5, 10))]
    q_path = solve_joint_path(plant, frame, twisted, home(cell), arm, plant_context=context,
                              free_axis_F=[0, 0, 1])
    check = context.Clone()
    for q, X in zip(q_path, twisted):
        plant.SetPositions(check, arm, q)
        z = plant.CalcRelativeTransform(check, plant.world_frame(), frame).rotation().col(2)
        assert np.dot(z, [0, 0, -1]) >= np.cos(1e-2) - 1e-12


def test_seed_is_start_checks_the_first_step(cell):
    plant, arm, frame, context = cell
    X_home = plant.CalcRelativeTransform(context, plant.world_frame(), frame)
    forward = [RigidTransform(X_home.rotation(), X_home.translation() + [dx, 0, 0])
               for dx in np.linspace(0.0, 0.1, 10)]
    q_path = solve_joint_path(plant, frame, forward, home(cell), arm, plant_context=context,
                              seed_is_start=True, max_joint_step=0.1)
    np.testing.assert_allclose(q_path[0], home(cell), atol=0.02)
    with pytest.raises(IkFailure, match="from q_seed") as failure:   # 0.3 m away
        solve_joint_path(plant, frame, descent(10), home(cell), arm, plant_context=context,
                         seed_is_start=True, max_joint_step=0.1)
    assert failure.value.index == 0

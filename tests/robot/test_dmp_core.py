"""Discrete DMPs learned from human-like demonstrations (esec_drake.robot.dmp_core).

Two demonstrations, built from minimum-jerk submovements like the block world's hand:
an arc that lifts, travels and lowers (start != goal), and the shake's hand path, which
goes up, down, up and back down to where it started (start == goal; x and y constant).
"""
import functools

import numpy as np
import pytest

from esec_drake.block_world.choreography import Submovement, SubmovementPath
from esec_drake.robot import dmp_core
from esec_drake.robot.dmp_core import Dmp, fit, rollout

RATE = 200.0  # Hz of the demonstrations

ARC = SubmovementPath((0.0, 0.0, 0.02), (
    Submovement(0.0, 0.6, (0.0, 0.0, 0.12)),     # lift
    Submovement(0.3, 1.3, (0.3, 0.1, 0.0)),      # travel, overlapping lift and lower
    Submovement(1.0, 1.6, (0.0, 0.0, -0.12))))   # lower
ARC_DURATION = 1.6
# the shake's strokes and pauses (esec_drake.block_world.actions.shake), ending on landing
SHAKE = SubmovementPath((0.1, 0.05, 0.0225), (
    Submovement(0.0, 1.3, (0.0, 0.0, 0.06)),
    Submovement(2.1, 3.6, (0.0, 0.0, -0.04)),
    Submovement(4.0, 5.5, (0.0, 0.0, 0.04)),
    Submovement(5.9, 7.3, (0.0, 0.0, -0.06))))
SHAKE_DURATION = 7.3


def sample(path: SubmovementPath, times) -> np.ndarray:
    return np.array([path.at(t) for t in times])


@functools.cache
def demonstration(name: str) -> tuple[np.ndarray, np.ndarray]:
    path, duration = {"arc": (ARC, ARC_DURATION), "shake": (SHAKE, SHAKE_DURATION)}[name]
    times = np.linspace(0.0, duration, int(round(duration * RATE)) + 1)
    return times, sample(path, times)


@functools.cache
def learned(name: str, rest: float = 0.0) -> Dmp:
    return fit(*demonstration(name), rest=rest)


def extent(positions: np.ndarray) -> float:
    """The largest range of any coordinate."""
    return float(np.ptp(positions, axis=0).max())


def rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


# ----------------------------------------------------------------------------- (a)

@pytest.mark.parametrize("name", ["arc", "shake"])
def test_reaches_the_demonstrated_goal_at_tau(name):
    """Both demonstrations land at their end: at tau the rollout is within 1 mm of the
    goal, still moving slowly (a few mm/s); fitted with a 5 % rest, it has stopped."""
    duration = {"arc": ARC_DURATION, "shake": SHAKE_DURATION}[name]
    for rest, tolerance, speed_limit in ((0.0, 1e-3, 5e-3), (0.05 * duration, 1e-4, 5e-4)):
        dmp = learned(name, rest)
        run = rollout(dmp)
        assert run.times[-1] == pytest.approx(dmp.tau)
        assert run.phase[-1] == pytest.approx(0.01)
        np.testing.assert_allclose(run.positions[-1], dmp.goal, atol=tolerance)
        assert np.linalg.norm(run.velocities[-1]) < speed_limit


def test_reaches_a_new_goal_and_settles():
    dmp = learned("arc", rest=0.1)
    goal = dmp.goal + np.array([0.05, -0.1, 0.03])
    run = rollout(dmp, goal=goal, duration=2.0 * dmp.tau)
    np.testing.assert_allclose(run.positions[-1], goal, atol=1e-3)
    assert np.linalg.norm(run.velocities[-1]) < 1e-3
    assert np.abs(run.accelerations[-1]).max() < 1e-2


def test_a_rest_keeps_the_system_at_the_goal_after_tau():
    """The shake lands at the end of its demonstration; fitted as is, the forcing term
    left at x = 0.01 lifts the hand off the goal after tau. A 5 % rest removes that."""
    landing, resting = learned("shake"), learned("shake", rest=0.05 * SHAKE_DURATION)
    assert resting.tau == pytest.approx(1.05 * SHAKE_DURATION)
    for dmp, bound in ((landing, None), (resting, 1e-4)):
        run = rollout(dmp, duration=2.0 * dmp.tau)
        after = run.positions[run.times > dmp.tau]
        drift = np.abs(after - dmp.goal).max()
        if bound is None:
            assert drift > 5e-3  # the documented failure, so the test above means something
        else:
            assert drift < bound


# ----------------------------------------------------------------------------- (b)

@pytest.mark.parametrize("name, path", [("arc", ARC), ("shake", SHAKE)])
def test_reproduces_its_demonstration(name, path):
    times, positions = demonstration(name)
    run = rollout(learned(name))
    error = rms(run.positions, sample(path, run.times))
    assert error < 0.03 * extent(positions)
    np.testing.assert_allclose(run.positions[0], positions[0])


def test_more_basis_functions_fit_closer():
    times, positions = demonstration("shake")
    runs = [rollout(fit(times, positions, n_basis=n), dt=0.005) for n in (10, 30)]
    errors = [rms(run.positions, sample(SHAKE, run.times)) for run in runs]
    assert errors[1] < 0.5 * errors[0]


# ----------------------------------------------------------------------------- (c)

def test_doubling_tau_doubles_the_duration_on_the_same_path():
    dmp = learned("arc")
    slow = rollout(dmp, tau=2.0 * dmp.tau)
    fast = rollout(dmp)
    assert slow.times[-1] == pytest.approx(2.0 * fast.times[-1])
    np.testing.assert_allclose(slow.positions[::2], fast.positions, atol=1e-6)
    np.testing.assert_allclose(2.0 * slow.velocities[::2], fast.velocities, atol=1e-5)
    np.testing.assert_allclose(slow.phase[::2], fast.phase, atol=1e-12)


# ----------------------------------------------------------------------------- (d)

def test_translating_start_and_goal_translates_the_path():
    dmp = learned("arc")
    offset = np.array([0.2, -0.15, 0.05])
    moved = rollout(dmp, start=dmp.start + offset, goal=dmp.goal + offset)
    np.testing.assert_allclose(moved.positions, rollout(dmp).positions + offset, atol=1e-12)


def test_a_new_goal_adds_a_smooth_monotone_transition():
    """The system is linear: a goal moved by dg adds the critically damped response to
    K dg (1 - x), which rises monotonically from 0 towards dg, to the learned path."""
    dmp = learned("arc")
    change = np.array([0.05, -0.1, 0.03])
    base = rollout(dmp, duration=1.5 * dmp.tau)
    moved = rollout(dmp, goal=dmp.goal + change, duration=1.5 * dmp.tau)
    progress = (moved.positions - base.positions) / change  # (T, 3), 0 .. 1
    assert np.all(np.diff(progress, axis=0) >= -1e-12)
    assert progress[0] == pytest.approx([0, 0, 0])
    assert progress.max() <= 1.0
    # the same progress in every dimension: the shape is changed only along dg
    np.testing.assert_allclose(progress, progress[:, :1] * np.ones(3), atol=1e-9)
    assert progress[-1, 0] > 0.99


# ----------------------------------------------------------------------------- (e)

def test_start_equal_goal_dimensions_stay_bounded():
    dmp = learned("shake")
    np.testing.assert_allclose(dmp.start, dmp.goal)
    np.testing.assert_allclose(dmp.weights[:, :2], 0.0, atol=1e-9)  # x, y never move
    base = rollout(dmp)
    np.testing.assert_allclose(base.positions[:, :2], np.broadcast_to(dmp.start[:2],
                                                                     (len(base.times), 2)))
    # a goal 1 mm above the start shifts the shake by at most 1 mm (a form that scaled f
    # by g - y0 would switch the shake off at g = y0, and amplify it near there)
    nudge = np.array([0.0, 0.0, 1e-3])
    nudged = rollout(dmp, goal=dmp.goal + nudge)
    shift = nudged.positions - base.positions
    assert np.all(np.isfinite(nudged.positions))
    assert shift[:, 2].min() >= -1e-12 and shift[:, 2].max() <= 1e-3
    np.testing.assert_allclose(shift[:, :2], 0.0)


def test_narrow_basis_functions_stay_finite_long_after_tau():
    """With 100 basis functions every psi_i underflows to 0 a while after tau; the forcing
    term must still be defined (it tends to 0 with the phase)."""
    dmp = fit(*demonstration("arc"), n_basis=100)
    run = rollout(dmp, duration=3.0 * dmp.tau, dt=0.005)
    assert np.all(np.isfinite(run.positions)) and np.all(np.isfinite(run.accelerations))
    np.testing.assert_allclose(run.positions[-1], dmp.goal, atol=1e-4)


# ----------------------------------------------------------------------------- (f)

@pytest.mark.parametrize("times, positions, message", [
    ([0.0, 0.1], np.zeros((2, 3)), "at least 3 samples"),
    ([0.0, 0.2, 0.1, 0.3], np.zeros((4, 3)), "strictly increasing"),
    ([0.0, 0.1, 0.1, 0.3], np.zeros((4, 3)), "strictly increasing"),
    ([0.0, 0.1, 0.2, 0.3], np.zeros((5, 3)), r"positions: expected shape \(len\(times\), d\)"),
    ([0.0, 0.1, 0.2, 0.3], np.zeros(4), r"positions: expected shape"),
    (np.zeros((4, 1)), np.zeros((4, 3)), "times: expected a 1-D array"),
    ([0.0, 0.1, np.nan, 0.3], np.zeros((4, 3)), "finite"),
])
def test_bad_demonstrations_are_refused(times, positions, message):
    with pytest.raises(ValueError, match=message):
        fit(times, positions)


def test_bad_rollout_arguments_are_refused():
    dmp = learned("arc")
    with pytest.raises(ValueError, match="goal: expected 3 finite values"):
        rollout(dmp, goal=[0.0, 0.0])
    with pytest.raises(ValueError, match="tau: need a finite value > 0"):
        rollout(dmp, tau=0.0)
    with pytest.raises(ValueError, match="rest"):
        fit(*demonstration("arc"), rest=-1.0)


# ----------------------------------------------------------------------------- (g)

def rk4_by_hand(dmp: Dmp, start, goal, tau: float, dt: float, n_steps: int):
    """The transformation system integrated step by step, as written in the module
    docstring: classical RK4 of tau y' = v, tau v' = K (a(x) - y) - D v over s = t / tau,
    the phase exact at every stage. (phase, y, dy/dt) per sample."""
    h, decay = dt / tau, np.exp(-dmp.alpha_x * dt / tau)

    def derivative(x, y, v):
        a = dmp_core.attractor(dmp, x, goal, start)
        return v, dmp.stiffness * (a - y) - dmp.damping * v

    x, y, v = 1.0, np.asarray(start, dtype=float), np.zeros(dmp.n_dims)
    samples = [(x, y, v / tau)]
    for _ in range(n_steps):
        x_half, x_end = x * np.sqrt(decay), x * decay
        k1 = derivative(x, y, v)
        k2 = derivative(x_half, y + 0.5 * h * k1[0], v + 0.5 * h * k1[1])
        k3 = derivative(x_half, y + 0.5 * h * k2[0], v + 0.5 * h * k2[1])
        k4 = derivative(x_end, y + h * k3[0], v + h * k3[1])
        y = y + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        v = v + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        x = x_end
        samples.append((x, y, v / tau))
    return [np.array(a) for a in zip(*samples)]


def test_rollout_equals_rk4_steps_by_hand():
    """rollout writes the RK4 step as a linear map and evaluates the attractor for all
    steps at once; it must give the plain step-by-step integration."""
    dmp = learned("arc")
    goal, start, tau = dmp.goal + [0.02, 0.0, -0.01], dmp.start + [0.0, 0.01, 0.0], 1.2
    run = rollout(dmp, start=start, goal=goal, tau=tau, dt=0.004)
    dt = run.times[1] - run.times[0]
    phase, positions, velocities = rk4_by_hand(dmp, start, goal, tau, dt, len(run.times) - 1)
    np.testing.assert_allclose(phase, run.phase, rtol=1e-13)
    np.testing.assert_allclose(positions, run.positions, atol=1e-12)
    np.testing.assert_allclose(velocities, run.velocities, atol=1e-12)


def test_learned_and_rolled_out_arrays_are_read_only():
    dmp = learned("arc")
    run = rollout(dmp, dt=0.01)
    for a in (dmp.weights, dmp.start, dmp.goal, run.positions, run.phase):
        with pytest.raises(ValueError):
            a[0] = 0.0
    with pytest.raises(AttributeError):
        dmp.tau = 2.0


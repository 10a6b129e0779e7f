"""The robot actions' numpy core (esec_drake.robot.action_plans): DMP replays towards new
goals, the Cartesian plans of the five actions from perceived boxes, the hand's aperture
over a plan and the timing of a plan (with a fake IK and the real toppra timing)."""
import functools

import numpy as np
import pytest

from esec_drake.robot import action_plans as ra
from esec_drake.robot.commands import ActionTargets
from esec_drake.robot.demonstrations import MOTIONS, demonstration
from esec_drake.robot.dmp_trajectory_source import CLOCK_ACCELERATION
from esec_drake.robot.joint_path import time_joint_path

# config1's layout (models/robot_cell/config1.dmd.yaml), as the camera would see it
LAYOUT = {  # name -> (x, y, z of the bottom)
    "box_1": (0.0, 0.26, 0.0), "block_1": (0.0, 0.26, 0.065),
    "box_3": (0.12, 0.0, 0.0), "block_3": (-0.10, 0.0, 0.0),
    "box_4": (0.0, -0.13, 0.0),
    "box_2": (0.08, -0.26, 0.0), "block_2": (-0.10, -0.26, 0.0),
}
TARGETS = {
    "take_down": ActionTargets("block_1", to=(0.0, 0.13)),
    "hide": ActionTargets("box_3", onto="block_3"),
    "shake": ActionTargets("box_4"),
    "push": ActionTargets("box_4", by=(0.08, 0.0)),
    "put_on_top": ActionTargets("block_2", onto="box_2"),
}
HAND_HOME = {0.0: np.array([-0.38, 0.0, 0.41]),      # left robot's grasp frame at home
             np.pi: np.array([0.38, 0.0, 0.41])}     # right robot's
# fake arm: the "joints" are the grasp frame's x, y, z (and four that never move)
V_MAX, A_MAX = np.full(7, 1.0), np.full(7, 10.0)


def perceived_box(name, x, y, z_bottom=0.0):
    sx, sy, sz = ra.OBJECT_SIZES[name.split("_")[0]]
    return [x - sx / 2, y - sy / 2, z_bottom, x + sx / 2, y + sy / 2, z_bottom + sz]


def boxes(**changes):
    out = {n: perceived_box(n, *p) for n, p in LAYOUT.items()}
    out.update(changes)
    return out


def fake_ik(points, q_seed):
    points = np.asarray(points)
    return np.column_stack([points, np.zeros((len(points), 4))])


def fake_time_path(q_path, clock, duration):
    """As DmpTrajectorySource._time_path: the DMP clock is one more coordinate."""
    s = np.asarray(clock, float) - clock[0]
    rate = s[-1] / duration
    return time_joint_path(np.column_stack([q_path, s]), np.append(V_MAX, rate),
                           np.append(A_MAX, CLOCK_ACCELERATION * rate), path_parameter=s)


@functools.cache
def cartesian(action, heading=0.0):
    return ra.plan_cartesian(action, TARGETS[action], boxes(), HAND_HOME[heading], heading)


@functools.cache
def timed(action, start=None):
    hand = HAND_HOME[0.0] if start is None else np.array(start)
    params = ra.MotionParams()
    plan = ra.plan_cartesian(action, TARGETS[action], boxes(), hand, 0.0, params)
    return plan, ra.time_plan(plan, fake_ik, fake_time_path, np.r_[hand, 0, 0, 0, 0], params)


def rotz(angle, v):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


# ------------------------------------------------------------------------------ replay

@pytest.mark.parametrize("motion", MOTIONS)
@pytest.mark.parametrize("turn", [0.0, 0.5 * np.pi, np.pi, -2.3])
def test_replay_starts_at_start_ends_at_goal_and_keeps_its_shape(motion, turn):
    """The demonstrated displacement turned about z (turn = pi: the opposite way): the
    replay goes from the start exactly to the goal, stays in the vertical plane of its
    displacement and an arc still rises by its demonstrated lift."""
    demo = demonstration(motion)
    start = np.array([0.1, -0.2, 0.3])
    goal = start + rotz(turn, demo.goal)
    times, positions, pieces = ra.replay(motion, start, goal, heading=0.7)
    np.testing.assert_allclose(positions[0], start, atol=1e-12)
    np.testing.assert_allclose(positions[-1], goal, atol=1e-12)
    assert np.all(np.diff(times) > 0)
    lift = demo.positions[:, 2].max() - demo.positions[0, 2]
    assert positions[:, 2].max() - start[2] == pytest.approx(lift, abs=1.5e-3)
    drop = demo.positions[0, 2] - demo.positions[:, 2].min()
    assert start[2] - positions[:, 2].min() == pytest.approx(drop, abs=1.5e-3)
    d = (goal - start)[:2]
    if np.linalg.norm(d) > 0.01:   # no sideways excursion off the vertical plane
        normal = np.array([-d[1], d[0]]) / np.linalg.norm(d)
        assert np.abs((positions[:, :2] - start[:2]) @ normal).max() < 1e-3
    else:                          # moves in place: x, y stay put
        assert np.abs(positions[:, :2] - start[:2]).max() < 1e-3
    # pieces: in order, contiguous, covering the whole replay, like the demonstration's
    assert [k for k, *_ in pieces] == [k for k, *_ in demo.pieces]
    assert pieces[0][1] == 0.0 and pieces[-1][2] == pytest.approx(times[-1])
    for (_, _, t1), (_, t0, _) in zip(pieces, pieces[1:]):
        assert t0 == pytest.approx(t1)


@pytest.mark.parametrize("motion", ["take_down", "hide", "put_on_top"])
@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_replayed_arc_rises_by_its_lift_for_other_distances(motion, scale):
    """An arc carried over a shorter or longer distance, the opposite way, still rises
    (about) by its demonstrated lift."""
    demo = demonstration(motion)
    start = np.array([0.0, 0.0, 0.1])
    d = demo.goal.copy()
    d[:2] *= -scale
    _, positions, _ = ra.replay(motion, start, start + d, 0.0)
    lift = demo.positions[:, 2].max()
    assert positions[:, 2].max() - start[2] == pytest.approx(lift, rel=0.15, abs=2e-3)
    np.testing.assert_allclose(positions[-1], start + d, atol=1e-12)


def test_replay_in_place_uses_the_heading():
    """A motion whose goal is its start (the shake) stays at its x, y, whatever the
    heading."""
    start = np.array([0.0, -0.13, 0.04])
    for heading in (0.0, np.pi):
        _, positions, _ = ra.replay("shake", start, start, heading)
        assert np.abs(positions[:, :2] - start[:2]).max() < 1e-6


# ------------------------------------------------------------------ the object's goal

def test_grasp_offset_and_sizes():
    np.testing.assert_allclose(ra.object_size("block_7"), (0.05, 0.05, 0.05))
    np.testing.assert_allclose(ra.object_size("box_2"), (0.09, 0.09, 0.065))
    np.testing.assert_allclose(ra.grasp_offset("block_1"), (0, 0, 0.025 - 0.025))
    np.testing.assert_allclose(ra.grasp_offset("box_1"), (0, 0, 0.0325 - 0.025))


def test_perceived_centre_is_the_top_minus_half_the_height():
    box = perceived_box("block_1", 0.02, 0.26, 0.065)
    box[2] -= 0.01   # a lower bottom (e.g. the camera sees the box's side) changes nothing
    np.testing.assert_allclose(ra.perceived_centre("block_1", box), (0.02, 0.26, 0.09))


def test_take_down_goal_is_the_table_spot():
    plan = cartesian("take_down")
    np.testing.assert_allclose(plan.goal, (0.0, 0.13, 0.025))
    np.testing.assert_allclose(plan.start_centre, (0.0, 0.26, 0.09))
    assert plan.object == "block_1" and plan.width == 0.05


def test_put_on_top_goal_is_centred_on_the_box_top():
    plan = cartesian("put_on_top")
    np.testing.assert_allclose(plan.goal, (0.08, -0.26, 0.065 + 0.025))


def test_hide_goal_is_over_the_block_on_the_table():
    plan = cartesian("hide")
    np.testing.assert_allclose(plan.goal, (-0.10, 0.0, 0.0325))
    assert plan.width == 0.09


def test_shake_goal_is_where_the_object_is():
    plan = cartesian("shake")
    np.testing.assert_allclose(plan.goal, plan.start_centre)


def test_push_by_is_in_the_acting_robots_frame():
    plan = cartesian("push", np.pi)
    np.testing.assert_allclose(plan.goal, (-0.08, -0.13, 0.0325), atol=1e-9)


# ------------------------------------------------------------------- the plan's phases

def expected_kinds(action):
    own = [k for k, *_ in demonstration(action).pieces]
    return ["move", "close"] + own + ["open", "move"]


@pytest.mark.parametrize("action", ra.ACTIONS)
@pytest.mark.parametrize("heading", [0.0, np.pi])
def test_phases_in_order(action, heading):
    plan = cartesian(action, heading)
    assert [p.kind for p in plan.phases] == expected_kinds(action)
    motions = [p.motion for p in plan.phases]
    assert motions == ["approach", "close"] + [action] * (len(motions) - 4) + ["open", "leave"]
    grasp = plan.start_centre + ra.grasp_offset(plan.object)
    release = plan.goal + ra.grasp_offset(plan.object)
    moves = [p for p in plan.phases if p.kind == "move"]
    # the pieces join up: hand start -> grasp -> release -> hand start
    np.testing.assert_allclose(moves[0].positions[0], HAND_HOME[heading], atol=1e-12)
    np.testing.assert_allclose(moves[0].positions[-1], grasp, atol=1e-12)
    np.testing.assert_allclose(moves[1].positions[0], grasp, atol=1e-9)
    np.testing.assert_allclose(moves[-2].positions[-1], release, atol=1e-12)
    np.testing.assert_allclose(moves[-1].positions[0], release, atol=1e-12)
    np.testing.assert_allclose(moves[-1].positions[-1], HAND_HOME[heading], atol=1e-12)
    # consecutive pieces of the action join (to 0.2 mm: the shake's DMP still creeps
    # during a demonstrated hold, which the plan holds still)
    for a, b in zip(moves[1:-1], moves[2:-1]):
        np.testing.assert_allclose(a.positions[-1], b.positions[0], atol=3e-4)
    close = plan.phases[1]
    assert close.seconds == ra.MotionParams().close_seconds
    assert plan.phases[-2].seconds == ra.MotionParams().open_seconds


@pytest.mark.parametrize("action", ra.ACTIONS)
@pytest.mark.parametrize("heading", [0.0, np.pi])
def test_approach_never_goes_below_the_grasp(action, heading):
    plan = cartesian(action, heading)
    grasp_z = (plan.start_centre + ra.grasp_offset(plan.object))[2]
    approach = np.vstack([p.positions for p in plan.phases if p.motion == "approach"])
    assert approach[:, 2].min() >= grasp_z - 0.01


# ---------------------------------------------------------------------- bad input

@pytest.mark.parametrize("action,targets,seen,message", [
    ("shake", ActionTargets("box_4"), {"box_1": perceived_box("box_1", 0, 0)},
     "no perceived object named box_4"),
    ("hide", ActionTargets("box_3", onto="block_3"),
     {"box_3": perceived_box("box_3", 0.12, 0.0)}, "no perceived object named block_3"),
    ("shake", ActionTargets("box_4"), {"box_4": [np.nan] * 6}, "box_4 is not visible"),
    ("put_on_top", ActionTargets("block_2", onto="box_2"),
     {"block_2": perceived_box("block_2", 0, 0), "box_2": [0, 0, np.nan, 0.1, 0.1, 0.065]},
     "box_2 is not visible"),
    ("throw", ActionTargets("box_4"), {}, "unknown action 'throw'; valid: hide, take_down"),
    ("take_down", ActionTargets("block_1"), {}, "take_down needs 'to"),
    ("push", ActionTargets("box_4"), {}, "push needs 'by"),
    ("shake", ActionTargets("cube_1"), {}, "object 'cube_1': unknown model"),
    ("hide", ActionTargets("box_3", onto="ball_1"), {}, "object 'ball_1': unknown model"),
    ("put_on_top", ActionTargets("block_2"), {}, "object '': unknown model"),
])
def test_bad_input_raises_a_clear_value_error(action, targets, seen, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        ra.plan_cartesian(action, targets, seen, HAND_HOME[0.0], 0.0)


def test_object_goal_unknown_action():
    with pytest.raises(ValueError, match="unknown action 'fly'"):
        ra.object_goal("fly", ActionTargets("block_1"), {"block_1": np.zeros(3)})


# ------------------------------------------------------------------- the hand's aperture

def sampled(plan, dt=1e-3):
    t = np.arange(0.0, plan.duration + 0.5, dt)
    a = np.array([plan.aperture(s) for s in t])
    return t, a[:, 0], a[:, 1]


@pytest.mark.parametrize("action", ra.ACTIONS)
def test_aperture_over_a_plan(action):
    cart, plan = timed(action)
    w = cart.width
    preshape, grasp = w + 2 * ra.PRESHAPE_GAP, w - plan.squeeze
    close0, close1 = plan.phase_start("close"), plan.phase_end("close")
    open0, open1 = plan.phase_start("open"), plan.phase_end("open")
    assert plan.aperture(0.0) == (ra.OPEN_APERTURE, 0.0)
    assert plan.aperture(close0 - 1e-6)[0] == pytest.approx(preshape, abs=1e-9)
    half = 0.5 * plan.phase_end("move", "approach")
    assert half < close0            # (a long approach: see the short-approach test)
    assert plan.aperture(half) == (pytest.approx(preshape), 0.0)
    assert plan.aperture(0.5 * (half + close0)) == (pytest.approx(preshape), 0.0)
    assert plan.aperture(close1)[0] == pytest.approx(grasp, abs=1e-12)
    assert plan.aperture(0.5 * (close1 + open0)) == (pytest.approx(grasp), 0.0)
    assert plan.aperture(open0)[0] == pytest.approx(grasp, abs=1e-12)
    assert plan.aperture(open1) == (ra.OPEN_APERTURE, 0.0)
    assert plan.aperture(plan.duration) == (ra.OPEN_APERTURE, 0.0)
    # continuous, its rate the derivative, within [grasp, open]
    t, a, rate = sampled(plan)
    assert np.abs(np.diff(a)).max() < 2e-4
    np.testing.assert_allclose(np.gradient(a, t), rate, atol=2e-3)
    assert a.min() >= grasp - 1e-12 and a.max() <= ra.OPEN_APERTURE + 1e-12
    # closing only in the close phase, opening only in the open phase and early approach
    approach_end = plan.phase_end("move", "approach")
    assert np.all(rate[(t > close0) & (t < close1)] <= 0)
    assert np.all(rate[(t > open0) & (t < open1)] >= 0)
    still = ((t > close1) & (t < open0)) | (t > open1)
    assert np.all(rate[still] == 0)
    assert np.all(rate[t < 0.5 * approach_end] <= 0)


@pytest.mark.parametrize("action", ra.ACTIONS)
def test_closure_and_holds(action):
    cart, plan = timed(action)
    t, _, _ = sampled(plan, dt=5e-3)
    c = np.array([plan.closure(s) for s in t])
    assert c.min() >= 0.0 and c.max() <= 1.0
    assert plan.closure(0.0) == 0.0
    grasp_from = max(plan.phase_end("close"), plan.phase_end("move", "approach"))
    open0 = plan.phase_start("open")
    assert plan.closure(grasp_from) == pytest.approx(1.0)
    h = np.array([plan.holds(s) for s in t])
    np.testing.assert_array_equal(h, (t >= grasp_from) & (t < open0))
    assert plan.holds(grasp_from) and not plan.holds(grasp_from - 1e-6)
    assert not plan.holds(open0) and plan.holds(open0 - 1e-6)
    assert np.all(c[h] == pytest.approx(1.0))


@pytest.mark.parametrize("start", [(0.0, -0.13, 0.12), (0.0, -0.13, 0.06), (-0.1, -0.13, 0.2)])
def test_aperture_continuous_for_a_short_approach(start):
    _, plan = timed("shake", start=start)
    assert plan.phase_end("move", "approach") < 3.0
    dt = 1e-3
    _, a, rate = sampled(plan, dt)
    # no jump: every 1 ms step is what the aperture's own (finite) rate allows, even
    # when the approach is so short (0.28 s) that the hand preshapes in 0.14 s
    assert np.abs(np.diff(a)).max() <= 1.01 * np.abs(rate).max() * dt + 1e-12
    assert np.abs(np.diff(a)).max() < 1e-3


def test_close_lasts_close_seconds():
    _, plan = timed("push")
    close = plan.phase_end("close") - plan.phase_start("close")
    assert close == pytest.approx(ra.MotionParams().close_seconds)


# ----------------------------------------------------------------------- time_plan

@pytest.mark.parametrize("action", ra.ACTIONS)
def test_time_plan_durations_and_holds(action):
    params = ra.MotionParams()
    cart, plan = timed(action)
    assert np.all(np.diff(plan.times) > 0)
    assert plan.times[0] == 0.0 and plan.duration == plan.times[-1]
    assert plan.q.shape == (len(plan.times), 7) and plan.v.shape == plan.q.shape
    np.testing.assert_allclose(plan.q[0, :3], HAND_HOME[0.0])
    assert len(plan.phases) == len(cart.phases)
    assert plan.phases[-1][3] == pytest.approx(plan.duration)
    arm_t = 0.0      # where the arm's own timeline is: the previous phase's end
    for phase, (kind, motion, t0, t1) in zip(cart.phases, plan.phases):
        assert (kind, motion) == (phase.kind, phase.motion)
        if kind == "move":
            assert t0 == pytest.approx(arm_t)
            inside = (plan.times >= t0) & (plan.times <= t1)
            length = np.linalg.norm(np.diff(phase.positions, axis=0), axis=1).sum()
            wanted = max(length / params.average_speed, params.min_piece_seconds)
            assert t1 - t0 >= 0.98 * wanted, (motion, t1 - t0, wanted)
            # (plus the DMP clock's ramps from and to rest, 1/CLOCK_ACCELERATION, which
            # tell in a short piece such as a 0.5 s shake stroke)
            assert t1 - t0 <= 1.10 * wanted + 1.0 / CLOCK_ACCELERATION, (motion, t1 - t0, wanted)
            # the (fake) arm follows the Cartesian piece from its start to its end
            np.testing.assert_allclose(plan.q[inside][-1, :3], phase.positions[-1], atol=1e-6)
        else:
            # a hold or hand phase lasts its own length and starts when the arm's
            # previous phase ends; the arm keeps still while it lasts
            assert t0 == pytest.approx(arm_t)
            assert t1 - t0 == pytest.approx(phase.seconds)
            still = (plan.times >= t0 - 1e-9) & (plan.times <= t1 + 1e-9)
            assert still.sum() >= 1
            assert np.ptp(plan.q[still], axis=0).max() < 1e-12, kind
            assert np.all(plan.v[still & (plan.times > t0 + 1e-9)] == 0.0)
        arm_t = t1
    # the arm at rest at the end, back where it started
    np.testing.assert_allclose(plan.q[-1, :3], HAND_HOME[0.0], atol=1e-6)
    np.testing.assert_allclose(plan.v[-1], 0.0, atol=1e-9)


@pytest.mark.parametrize("action", ["take_down", "hide", "shake"])
def test_time_plan_close_starts_when_the_arm_has_arrived(action):
    """The close starts when the approach's move ends (the arm has arrived, at rest) and
    lasts close_seconds, the arm still meanwhile; the action's move starts when the
    close is over, and the grasp holds from then on."""
    params = ra.MotionParams()
    _, plan = timed(action)
    approach_end = plan.phase_end("move", "approach")
    assert plan.phase_start("close") == pytest.approx(approach_end)
    at_arrival = np.argmin(np.abs(plan.times - approach_end))
    np.testing.assert_allclose(plan.v[at_arrival], 0.0, atol=1e-9)
    assert plan.phase_end("close") == pytest.approx(approach_end + params.close_seconds)
    assert plan.phase_start("move", action) == pytest.approx(plan.phase_end("close"))
    assert not plan.holds(plan.phase_end("close") - 1e-6)
    assert plan.holds(plan.phase_end("close") + 1e-6)
    assert plan.phase_end("open") - plan.phase_start("open") == pytest.approx(params.open_seconds)


def test_sample_path_keeps_the_ends_and_spacing():
    t = np.linspace(0, 1, 501)
    p = np.column_stack([t * 0.3, np.zeros_like(t), np.zeros_like(t)])
    ts, ps = ra.sample_path(t, p, 0.01)
    assert ts[0] == 0.0 and ts[-1] == 1.0
    steps = np.linalg.norm(np.diff(ps, axis=0), axis=1)
    assert steps.max() <= 0.01 + 1e-12 and len(ts) >= 30


@pytest.mark.parametrize("action", ["take_down", "shake"])
def test_time_plan_times_strictly_increasing(action):
    _, plan = timed(action)
    assert np.all(np.diff(plan.times) > 0)

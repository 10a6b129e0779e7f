"""What a robot does for each of the five actions (numpy core of DmpTrajectorySource).

An action is five phases of the hand's grasp frame G (world metres, the hand pointing
down, turned to the robot's own heading):

    approach (DMP)  ->  close the fingers  ->  the action (DMP)  ->  open  ->  leave (DMP)

The goals come from the perceived objects (boxes from the camera pipeline): the object's
centre is the centre of its perceived box in x, y and its perceived top minus half its
known height in z (the top is what an overhead camera sees best). Each DMP is replayed
from where the hand is to the goal in a task frame whose x axis points along the
horizontal displacement (the demonstrations were recorded moving along +x), so an arc
stays an arc whichever way the robot carries the object. The replayed path is cut at
the demonstration's rests; every piece becomes a joint path (IK) timed by toppra, its
duration in proportion to its length: the paper's constant average velocity.

Objects are known models: ``block_*`` is a 5 cm cube, ``box_*`` a bottomless box.
(No ``from __future__ import annotations``: MotionParams is read with yaml_load_typed.)
"""
from dataclasses import dataclass, field

import numpy as np

from esec_drake.block_world.choreography import min_jerk
from esec_drake.robot import dmp_core
from esec_drake.robot.commands import ActionTargets
from esec_drake.robot.demonstrations import demonstration, learned_dmp

ACTIONS = ("hide", "take_down", "put_on_top", "push", "shake")
OPEN_APERTURE = 0.15   # m, between the finger pads of the open hand (esec_drake.robot.hand_geometry)
PRESHAPE_GAP = 0.018   # m, between each pad and the object's face as the hand comes down
OBJECT_SIZES = {"block": (0.05, 0.05, 0.05), "box": (0.09, 0.09, 0.065)}
# How far below an object's top the grasp frame (where the finger pads meet) is held:
# low enough that the fingertips come within the ESEC's near distance (0.10 m) of the
# table before they close, as a human hand gripping a block low does (the block world's
# hand and every one of its templates), high enough that they never touch the table.
GRASP_DEPTH = {"block": 0.025, "box": 0.025}


def object_type(name: str) -> str:
    kind = name.split("_", 1)[0]
    if kind not in OBJECT_SIZES:
        raise ValueError(f"object {name!r}: unknown model (names start with "
                         f"{' or '.join(OBJECT_SIZES)})")
    return kind


def object_size(name: str) -> np.ndarray:
    return np.array(OBJECT_SIZES[object_type(name)])


def grasp_offset(name: str) -> np.ndarray:
    """The grasp frame's position in the object's frame (origin at its centre)."""
    h = object_size(name)[2]
    return np.array([0.0, 0.0, 0.5 * h - GRASP_DEPTH[object_type(name)]])


@dataclass
class MotionParams:
    """Timing of the robot's motions: ``average_speed`` m/s of the hand along every
    path piece (the paper: durations in proportion to path length), with no piece
    shorter than ``min_piece_seconds`` (default 0: the paper's rule alone; the event
    chain's columns need no minimum duration, and a 4.5 cm shake stroke at 0.09 m/s,
    0.5 s, still outlasts the DSR's 1/3 s window); the hand takes ``open_seconds`` to
    open (the paper's slow hand) and ``close_seconds`` to close from its preshape (see
    RobotPlan.aperture) once the arm has arrived at the end of the approach; the grasp
    holds from when the fingers have closed. ``sample_spacing`` m between IK samples
    along a path."""

    average_speed: float = 0.09
    min_piece_seconds: float = 0.0
    open_seconds: float = 1.6
    close_seconds: float = 0.6
    sample_spacing: float = 0.01


def perceived_centre(name: str, box) -> np.ndarray:
    """An object's centre from its perceived world box ``[xmin ymin zmin xmax ymax zmax]``."""
    box = np.asarray(box, dtype=float)
    if not np.all(np.isfinite(box)):
        raise ValueError(f"{name} is not visible: cannot plan with it")
    return np.array([0.5 * (box[0] + box[3]), 0.5 * (box[1] + box[4]),
                     box[5] - 0.5 * object_size(name)[2]])


def object_goal(action: str, targets: ActionTargets, centres: dict,
                heading: float = 0.0) -> np.ndarray:
    """Where the taken object's centre is to end up (a push's ``by`` is in the acting
    robot's frame: forward along ``heading``, then left)."""
    obj = targets.object
    c = centres[obj]
    h = object_size(obj)[2]
    if action == "take_down":
        return np.array([targets.to[0], targets.to[1], 0.5 * h])
    if action == "put_on_top":
        base = centres[targets.onto]
        return np.array([base[0], base[1], base[2] + 0.5 * object_size(targets.onto)[2] + 0.5 * h])
    if action == "hide":
        under = centres[targets.onto]
        return np.array([under[0], under[1], 0.5 * h])
    if action == "push":
        cos, sin = np.cos(heading), np.sin(heading)
        forward, left = targets.by
        return c + np.array([cos * forward - sin * left, sin * forward + cos * left, 0.0])
    if action == "shake":
        return c.copy()
    raise ValueError(f"unknown action {action!r}; valid: {', '.join(ACTIONS)}")


def check_targets(action: str, targets: ActionTargets) -> None:
    """Clear errors for a scenario whose action targets are incomplete."""
    if action not in ACTIONS:
        raise ValueError(f"unknown action {action!r}; valid: {', '.join(ACTIONS)}")
    object_type(targets.object)
    if action in ("put_on_top", "hide"):
        object_type(targets.onto)
    if action == "take_down" and len(targets.to) != 2:
        raise ValueError("take_down needs 'to: [x, y]' (the table spot)")
    if action == "push" and len(targets.by) != 2:
        raise ValueError("push needs 'by: [dx, dy]' (the displacement)")


def replay(motion: str, start, goal, heading: float) -> tuple[np.ndarray, np.ndarray, tuple]:
    """The DMP of ``motion`` from ``start`` to ``goal`` (world): (times, positions,
    pieces), in a task frame turned to the horizontal displacement (or ``heading``, the
    robot's yaw, when the motion stays in place)."""
    demo = demonstration(motion)
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    d, demo_d = goal[:2] - start[:2], demo.goal[:2]
    if np.linalg.norm(d) > 0.01 and np.linalg.norm(demo_d) > 0.01:
        yaw = np.arctan2(d[1], d[0]) - np.arctan2(demo_d[1], demo_d[0])
    else:
        yaw = heading
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # task frame -> world
    # The DMP is replayed as demonstrated and scaled along each task-frame axis to the
    # new displacement (the spatial scaling of Ijspeert et al. 2013): the path keeps its
    # shape, a final vertical descent stays vertical. Axes the demonstration does not
    # move along (a shake's, a hide's height) keep their demonstrated excursions, and
    # what remains of the displacement there is spread smoothly over the motion. (A
    # Pastor-form DMP given the new goal directly lags it by 3.4 % of the change at tau
    # and closes the rest slowly: a slow sideways creep just as the hand comes down.)
    dmp = learned_dmp(motion)
    rolled = dmp_core.rollout(dmp, tau=dmp.tau, dt=1.0 / 200.0)
    times = np.asarray(rolled.times)
    shown = np.asarray(rolled.positions) - demo.positions[0]
    d_demo, d = shown[-1], R.T @ (goal - start)
    moves = np.abs(d_demo) > 0.01
    scale = np.where(moves, d / np.where(moves, d_demo, 1.0), 1.0)
    task = shown * scale
    task = task + np.outer(min_jerk(times / times[-1]), d - task[-1])
    positions = start + task @ R.T
    kind, t0, _ = demo.pieces[-1]
    pieces = demo.pieces[:-1] + ((kind, t0, float(times[-1])),)
    return times, positions, pieces


@dataclass(frozen=True)
class Phase:
    """One phase of a plan: ``kind`` "move" (a Cartesian path) / "hold" / "close" /
    "open"; ``motion`` names the DMP it comes from. A hand phase starts when the arm's
    previous phase ends, and the arm keeps still while it lasts."""

    kind: str
    motion: str
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))  # the DMP's clock
    seconds: float = 0.0


@dataclass(frozen=True)
class CartesianPlan:
    """The hand's whole action before timing: phases, the grasp width, the object and
    where its centre is to end up."""

    action: str
    object: str
    width: float
    phases: tuple[Phase, ...]
    goal: np.ndarray
    start_centre: np.ndarray


def _pieces(motion: str, times, positions, pieces) -> list[Phase]:
    out = []
    for kind, t0, t1 in pieces:
        if kind == "hold":
            out.append(Phase("hold", motion, seconds=t1 - t0))
            continue
        sel = (times >= t0 - 1e-9) & (times <= t1 + 1e-9)
        out.append(Phase("move", motion, positions[sel], times[sel]))
    return out


def plan_cartesian(action: str, targets: ActionTargets, boxes: dict, hand_start,
                   heading: float, params: MotionParams = MotionParams()) -> CartesianPlan:
    """The grasp frame's path for ``action`` from ``hand_start`` (the grasp frame's
    position now), with goals from the perceived ``boxes`` (name -> world box)."""
    check_targets(action, targets)
    needed = [targets.object] + ([targets.onto] if targets.onto else [])
    missing = [n for n in needed if n not in boxes]
    if missing:
        raise ValueError(f"{action}: no perceived object named {', '.join(missing)}")
    centres = {n: perceived_centre(n, boxes[n]) for n in needed}
    obj = targets.object
    offset = grasp_offset(obj)
    grasp = centres[obj] + offset
    goal = object_goal(action, targets, centres, heading)
    release = goal + offset
    hand_start = np.asarray(hand_start, float)
    phases: list[Phase] = []
    for motion, a, b in (("approach", hand_start, grasp), (action, grasp, release),
                         ("leave", release, hand_start)):
        phases += _pieces(motion, *replay(motion, a, b, heading))
        if motion == "approach":
            phases.append(Phase("close", "close", seconds=params.close_seconds))
        elif motion == action:
            phases.append(Phase("open", "open", seconds=params.open_seconds))
    width = float(object_size(obj)[0])
    return CartesianPlan(action, obj, width, tuple(phases), goal, centres[obj])


def sample_path(times: np.ndarray, positions: np.ndarray, spacing: float):
    """Every k-th sample of a path so that consecutive points are at most about
    ``spacing`` apart (end points kept): (times, positions)."""
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    k = max(1, int(spacing / max(float(steps.max(initial=0.0)), 1e-12)))
    index = np.unique(np.append(np.arange(0, len(times), k), len(times) - 1))
    return times[index], positions[index]


@dataclass(frozen=True)
class RobotPlan:
    """A timed action: the arm's joint trajectory samples (``times`` from the action's
    start, ``q``, ``v``) and the hand's aperture over the same time;
    ``phases`` names what happens when: ``(kind, motion, t0, t1)``."""

    action: str
    object: str
    width: float
    goal: np.ndarray
    start_centre: np.ndarray
    times: np.ndarray
    q: np.ndarray
    v: np.ndarray
    phases: tuple[tuple[str, str, float, float], ...]
    squeeze: float = 0.006

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def aperture(self, t: float) -> tuple[float, float]:
        """(aperture, its rate) at ``t`` seconds into the action: the distance (m) the
        finger pads are apart, and how fast it changes (m/s). The hand opens wide only
        while it leaves; on the way in it preshapes to the object's width plus
        PRESHAPE_GAP on each side, as a reaching person's hand does (so the pads come
        down close around the object, but not touching it); once the arm has arrived at
        the end of the approach it closes to ``squeeze`` inside the faces, so that the
        pads press on them."""
        grasp, preshape = self.width - self.squeeze, self.width + 2.0 * PRESHAPE_GAP
        approach_end = self.phase_end("move", "approach")
        knots = ((0.0, OPEN_APERTURE),
                 (min(0.5 * approach_end, self.phase_start("close")), preshape))
        for kind, _, t0, t1 in self.phases:
            if kind == "close":
                knots += ((t0, preshape), (t1, grasp))
            elif kind == "open":
                knots += ((t0, grasp), (t1, OPEN_APERTURE))
        for (t0, a0), (t1, a1) in zip(knots, knots[1:]):
            if t < t1:
                if t < t0:
                    return a0, 0.0
                s = (t - t0) / (t1 - t0)
                return (a0 + (a1 - a0) * float(min_jerk(np.array(s))),
                        (a1 - a0) * 30.0 * s * s * (1.0 - s) ** 2 / (t1 - t0))
        return knots[-1][1], 0.0

    def closure(self, t: float) -> float:
        """How closed the hand is at ``t``: 0 wide open .. 1 closed on the object."""
        a, _ = self.aperture(t)
        return float(np.clip((OPEN_APERTURE - a) / (OPEN_APERTURE - self.width + self.squeeze), 0, 1))

    def holds(self, t: float) -> bool:
        """Whether the hand holds the object at ``t``: from when the fingers have closed
        on it (the arm has come to rest before) until the fingers start to open."""
        grasp = max(self.phase_end("close"), self.phase_end("move", "approach"))
        return grasp <= t < self.phase_start("open")

    def phase_end(self, kind: str, motion: str | None = None) -> float:
        for k, m, _, t1 in self.phases:
            if k == kind and (motion is None or m == motion):
                return t1
        raise KeyError(kind)

    def phase_start(self, kind: str, motion: str | None = None) -> float:
        for k, m, t0, _ in self.phases:
            if k == kind and (motion is None or m == motion):
                return t0
        raise KeyError(kind)


def time_plan(cartesian: CartesianPlan, solve_ik, time_path, q_start,
              params: MotionParams = MotionParams(), rate: float = 100.0) -> RobotPlan:
    """IK and toppra for every piece of ``cartesian``; holds and hand phases keep the
    arm still.

    A piece lasts its length over ``average_speed`` (at least ``min_piece_seconds``) and
    keeps its DMP's time course: toppra times the joint path over the DMP's clock with
    that clock's rate capped (so a careful lowering stays slower than the carry before
    it), within the joint limits. ``solve_ik(points (N x 3), q_seed) -> q (N x 7)`` and
    ``time_path(q (N x 7), clock (N,), duration) -> TimedJointPath`` (see
    DmpTrajectorySource) are passed in, so this core stays free of a plant.
    """
    q_now = np.asarray(q_start, float)
    times, qs, vs = [np.array([0.0])], [q_now[None, :]], [np.zeros((1, q_now.size))]
    phases, t = [], 0.0
    for phase in cartesian.phases:
        if phase.kind == "move":
            clock, points = sample_path(phase.times, phase.positions, params.sample_spacing)
            q_path = solve_ik(points, q_now)
            length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
            timed = time_path(q_path, clock, max(length / params.average_speed,
                                                 params.min_piece_seconds))
            n = max(2, int(np.ceil(timed.duration * rate)) + 1)
            local = np.linspace(0.0, timed.duration, n)[1:]
            times.append(t + local)
            qs.append(np.atleast_2d(timed.value(local))[:, :q_now.size])
            vs.append(np.atleast_2d(timed.velocity(local))[:, :q_now.size])
            q_now = qs[-1][-1]
            seconds = timed.duration
        else:   # a hold or a hand phase: the arm keeps still meanwhile
            seconds = phase.seconds
            if seconds > 0.0:
                n = max(2, int(np.ceil(seconds * rate)) + 1)
                local = np.linspace(0.0, seconds, n)[1:]
                times.append(t + local)
                qs.append(np.repeat(q_now[None, :], local.size, axis=0))
                vs.append(np.zeros((local.size, q_now.size)))
        phases.append((phase.kind, phase.motion, t, t + seconds))
        t += seconds
    return RobotPlan(cartesian.action, cartesian.object, cartesian.width, cartesian.goal,
                     cartesian.start_centre, np.concatenate(times), np.vstack(qs),
                     np.vstack(vs), tuple(phases))

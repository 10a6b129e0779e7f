"""The robot cell's commands and reports: what the Sequencer sends a robot's
DmpTrajectorySource and what that source reports back (abstract-valued ports)."""
from __future__ import annotations

from dataclasses import dataclass, field

from esec_drake.port_values import SharedWhenCopied


@dataclass(frozen=True)
class ActionTargets:
    """Which objects an action uses in a configuration (the scenario YAML's ``actions``).

    ``object`` is what the hand takes; ``onto`` the box a block is put on (put_on_top) or
    the block a box is put over (hide); ``to`` the table spot (x, y) a block is taken down
    to (take_down); ``by`` the displacement (x, y) of a push.
    """

    object: str = ""
    onto: str = ""
    to: tuple = ()
    by: tuple = ()


IDLE, RUNNING, DONE, FAILED = "idle", "running", "done", "failed"


@dataclass(frozen=True)
class RobotCommand(SharedWhenCopied):
    """Perform ``action`` on ``targets``; a new ``serial`` starts a new action (0: none)."""

    serial: int = 0
    action: str = ""
    targets: ActionTargets = field(default_factory=ActionTargets)


@dataclass(frozen=True)
class RobotStatus(SharedWhenCopied):
    """How a robot's current action goes: ``state`` idle / running / done / failed;
    ``start``/``end`` sim times (``end`` planned while running); ``object`` it takes and
    ``goal``, where that object's centre is to end up; ``holding`` the object the hand
    holds now ("" when none); ``closure`` of the hand (0 open .. 1 closed); ``reason``
    why it failed; ``phases`` ``(kind, motion, t0, t1)`` in sim time."""

    serial: int = 0
    state: str = IDLE
    action: str = ""
    object: str = ""
    start: float = 0.0
    end: float = 0.0
    goal: tuple = ()
    holding: str = ""
    closure: float = 0.0
    reason: str = ""
    phases: tuple = ()

"""Every threshold of the relations and the event chain, in one typed object."""

from dataclasses import dataclass


@dataclass(frozen=True)
class RelationParams:
    """Thresholds of the ESEC relations (paper, Materials and Methods), SI units.

    Attributes:
        touch_tolerance: m. Two objects touch (T) when their point clouds come this close
            (k-d tree), or, without clouds, when their boxes do. Default 1 cm.
        enclosure_gap: m. An object whose footprint lies within another's touches it when
            the vertical gap between their boxes is at most this: the paper counts a cover
            over an object as touching it. It is wider than ``touch_tolerance`` because a
            camera loses the enclosed object's top behind the cover's wall (about the
            wall-to-object clearance times the tangent of the viewing angle, plus a pixel).
        stable_distance: m, the paper's epsilon = 1 cm. Over one DSR window an object
            whose box centre moved more than this is "moving" (MT/HT/FMT), and a
            box-to-box distance that changed by more than this is getting close (GC) or
            moving apart (MA); otherwise the pair is stable (S).
        near_distance: m, the paper's 10 cm. Boxes farther apart than this have no
            static relation (O) and no dynamic one (Q).
        dsr_window: s, the DSR looks back this far (paper: 10 frames at 30 fps).
        min_duration: s. A change of the chain must persist this long to make a column;
            shorter ones are flicker and are dropped. It is longer than ``dsr_window`` so
            that the DSR's lag behind a touch event merges into that event's column.
        min_points: a camera object with fewer visible points counts as not visible.
    """

    touch_tolerance: float = 0.01
    enclosure_gap: float = 0.02
    stable_distance: float = 0.01
    near_distance: float = 0.10
    dsr_window: float = 10 / 30
    min_duration: float = 0.5
    min_points: int = 12

    def __post_init__(self):
        for name in ("touch_tolerance", "enclosure_gap", "stable_distance", "near_distance", "dsr_window",
                     "min_duration"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RelationParams.{name} must be > 0, got {getattr(self, name)}")

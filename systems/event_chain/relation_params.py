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
        dsr_window: s, the DSR looks back this far (paper: 10 frames at 30 fps). A DSR
            cell that sees a motion stop is dated this much earlier (the event chain).
        flicker_time: s. A cell's new value must persist this long to be a change of the
            chain; one that reverts sooner is flicker (camera noise, a box edge grazing
            the touch tolerance) and is dropped. Touch events that give roles are
            confirmed after it too. Default 0.2 s (6 frames at 30 fps); see
            docs/design.md section "Event chain columns" for the measurements.
        merge_window: s. Changes whose onsets lie within this of a column's first
            change share that column; later ones make the next. Default 0.07 s: what
            one event changes is seen within two frames at 30 fps (a touch's T/N and
            its SSR's touch form in the same frame, a camera's cloud a frame later),
            while two events 0.1 s apart (a grasp, then the lift) are two columns. At
            most 0.1 s.
        dsr_makes_columns: whether a DSR change alone makes a column. Default False:
            columns are the touching (T/N) and static (SSR) events, and each records the
            DSR state dated at it, as every column of the paper's Figure 1 does (none of
            its columns changes DSR cells alone); a change of a motion's speed or
            direction in mid-air is then no event. True makes a column at every DSR
            change too (docs/design.md section "Event chain columns").
        min_points: a camera object with fewer visible points counts as not visible.
    """

    touch_tolerance: float = 0.01
    enclosure_gap: float = 0.02
    stable_distance: float = 0.01
    near_distance: float = 0.10
    dsr_window: float = 10 / 30
    flicker_time: float = 0.2
    merge_window: float = 0.07
    dsr_makes_columns: bool = False
    min_points: int = 12

    def __post_init__(self):
        for name in ("touch_tolerance", "enclosure_gap", "stable_distance", "near_distance",
                     "dsr_window", "flicker_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RelationParams.{name} must be > 0, got {getattr(self, name)}")
        if not 0 <= self.merge_window <= 0.1:
            raise ValueError("RelationParams.merge_window must be in [0, 0.1] s, got "
                             f"{self.merge_window}")

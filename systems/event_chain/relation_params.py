"""Every threshold of the relations and the event chain, in one typed object."""

from dataclasses import dataclass

# RelationParams.dsr_columns
DSR_COLUMNS = ("none", "objects", "all")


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
        dsr_columns: which DSR changes make a column on their own, one of
            ``DSR_COLUMNS``. "objects" (default): a change into or out of FMT between two
            objects (roles 1, 2, 3), MT or HT to FMT or back: one starts or stops moving
            across the other that stays still (a knife that starts to saw on the bread,
            a stick that stirs against the bowl). The pair's touching and static
            relations do not change then, so without it a cut's sawing is not in its
            chain. Changes of pairs with the hand or the ground are left out: a hand or
            an object arrives on something still moving and stops (a column per touch),
            a hand slides on the table before it grips; that is style. "none": only T/N
            and SSR changes, as every column of the paper's Figure 1 (none of its
            columns changes DSR cells alone). "all": every DSR change, also a change of
            a motion's speed or direction in mid-air (docs/design.md section "Event chain
            columns" for the measurements).
        min_points: a camera object with fewer visible points counts as not visible.
    """

    touch_tolerance: float = 0.01
    enclosure_gap: float = 0.02
    stable_distance: float = 0.01
    near_distance: float = 0.10
    dsr_window: float = 10 / 30
    flicker_time: float = 0.2
    merge_window: float = 0.07
    dsr_columns: str = "objects"
    min_points: int = 12

    def __post_init__(self):
        for name in ("touch_tolerance", "enclosure_gap", "stable_distance", "near_distance",
                     "dsr_window", "flicker_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RelationParams.{name} must be > 0, got {getattr(self, name)}")
        if not 0 <= self.merge_window <= 0.1:
            raise ValueError("RelationParams.merge_window must be in [0, 0.1] s, got "
                             f"{self.merge_window}")
        if self.dsr_columns not in DSR_COLUMNS:
            raise ValueError(f"RelationParams.dsr_columns must be one of {DSR_COLUMNS}, "
                             f"got {self.dsr_columns!r}")

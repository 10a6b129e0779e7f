"""Text rendering of an event chain in the layout of the paper's Figure 1 (for people).

Rows R1-R10 are T/N, R11-R20 SSR, R21-R30 DSR, one per role pair; columns C0, C1, ...
A cell is blank where it equals the cell to its left, as in the figure (the JSON always
holds the full state). With ``sec`` only the T/N rows are shown.
"""
from __future__ import annotations

from esec_drake.event_chain.port_types import Esec

_SUB = (("tn", "T/N"), ("ssr", "SSR"), ("dsr", "DSR"))


def format_esec(esec: Esec, sec: bool = False, fill: bool = False) -> str:
    """The chain as a table; ``fill`` writes every cell instead of blanking repeats."""
    cols = esec.columns
    width = max([5] + [len(v) for c in cols for s, _ in _SUB for v in getattr(c, s)])
    head = f"{'':4}{'':8}" + "".join(f"{'C%d' % k:>{width + 1}}" for k in range(len(cols)))
    times = f"{'':4}{'t [s]':8}" + "".join(f"{c.t:>{width + 1}.2f}" for c in cols)
    lines = [head, times]
    row = 0
    for sub, title in _SUB[:1] if sec else _SUB:
        lines.append(f"-- {title}")
        for i, pair in enumerate(esec.pairs):
            row += 1
            cells, prev = [], None
            for c in cols:
                v = getattr(c, sub)[i]
                cells.append(v if fill or v != prev else "")
                prev = v
            lines.append(f"R{row:<3}{pair:8}" + "".join(f"{v:>{width + 1}}" for v in cells))
    roles = ", ".join(f"{r}={n}" for r, n in esec.roles.items() if n is not None)
    tot = "" if esec.tot is None else f"; Tot = {esec.tot:.2f} s"
    lines.append(f"roles: {roles}{tot}; {len(cols)} columns")
    return "\n".join(lines)

"""The acceptance anchor: a natural Hide in the block world yields Figure 1's ESEC.

With the geometry oracle (the paper's VR "simulated vision": every event known from the
scene) the T/N sub-table equals the paper's Figure 1 cell for cell, in eight columns.
SSR/DSR cells that differ are listed one by one below with the geometric reason; any
other difference fails. The camera sees one T/N event earlier, for a geometric reason
stated in its test.
"""
import json

import pytest

from esec_drake.block_world.actions import hide
from esec_drake.diagrams.block_world import SCENARIO, simulate_scene
from esec_drake.resources import reference_file

REFERENCE = reference_file("figure1_hide_esec.json")

# (column, sub-table, pair): (figure, ours, why)
TRAVELLING = ("the cover comes to touch the block (its footprint inside the cover's, 2 cm "
              "below it) while still travelling sideways over it, before it is lowered: "
              "the gaps to the block and the table do not shrink yet")
DIFFERENCES = {
    (1, "dsr", "H,G"): ("S", "GC", "our hand enters the table's near zone while descending "
                        "to grip the cover low, so the hand-table gap is shrinking then"),
    (4, "ssr", "H,2"): ("Ab", "Ar", "the hand holds the cover by its side wall, so it is "
                        "beside the covered block, not over it: their footprints are apart"),
    (4, "dsr", "H,2"): ("GC", "S", TRAVELLING),
    (4, "dsr", "H,G"): ("GC", "S", TRAVELLING),
    (4, "dsr", "1,G"): ("GC", "S", TRAVELLING),
    (6, "ssr", "H,1"): ("Ab", "Ar", "released, the hand withdraws sideways from the cover's "
                        "side wall, lateral to it"),
    (6, "ssr", "H,G"): ("Ar", "Ab", "our hand leaves over the table (up and away), so it is "
                        "above the table until it is 10 cm from it; the figure's hand was "
                        "already past the ground's edge"),
}


@pytest.fixture(scope="module")
def figure1():
    with open(REFERENCE) as f:
        return json.load(f)


def differences(esec, ref):
    out = {}
    for k, (r, c) in enumerate(zip(ref["columns"], esec.columns)):
        for sub in ("ssr", "dsr"):
            for pair, want, got in zip(ref["pairs"], r[sub], getattr(c, sub)):
                if want != got:
                    out[(k, sub, pair)] = (want, got)
    return out


def tn_columns(esec):
    return [c.tn for c in esec.columns]


def test_hide_gives_figure1(figure1):
    esec = simulate_scene("hide", 0, "oracle").esec
    assert tn_columns(esec) == [tuple(c["tn"]) for c in figure1["columns"]]
    assert len(esec.columns) == 8
    assert esec.roles == {"H": "hand", "1": "cover", "2": "block", "3": None, "G": "table"}
    got = differences(esec, figure1)
    assert got == {key: (fig, ours) for key, (fig, ours, _) in DIFFERENCES.items()}
    # Tot: from the hand's first to its last appearance in view
    assert 11.0 < esec.tot < 16.0
    times = [c.t for c in esec.columns]
    assert times == sorted(times) and times[0] == 0.0


@pytest.mark.camera
def test_hide_with_the_camera_sees_the_block_go_before_the_cover_lands(figure1):
    """The camera loses the block behind the cover's walls while the cover is still
    about 2 cm above the table: the block is absent (A) a few frames before the cover
    touches the table, two events where the figure's simulated vision had one (C5). The
    other T/N columns are the figure's."""
    esec = simulate_scene("hide", 0, "camera").esec
    figure = [tuple(c["tn"]) for c in figure1["columns"]]
    ours = tn_columns(esec)
    assert len(ours) == 9
    c5 = figure[5]
    absent_first = tuple("N" if pair == "1,G" else cell for pair, cell in zip(figure1["pairs"], c5))
    assert ours == figure[:5] + [absent_first] + figure[5:]
    assert 0.0 < esec.columns[6].t - esec.columns[5].t < 0.5


@pytest.mark.parametrize("variant", [1, 7, 13, 22, 29])
def test_hide_variants_keep_figure1_tn_events(variant, figure1):
    """Every demonstrator's hide has the figure's T/N events in the figure's order (its
    SEC); a variant may add SSR-only columns (a hand carried higher than the near
    distance above the table, say)."""
    esec = simulate_scene("hide", variant, "oracle").esec
    figure_sec = [tuple(c["tn"]) for k, c in enumerate(figure1["columns"])
                  if k == 0 or c["tn"] != figure1["columns"][k - 1]["tn"]]
    assert tn_columns(esec.sec()) == figure_sec


def test_variants_differ_and_are_seeded():
    import numpy as np
    a, b, c = hide(3), hide(3), hide(4)
    for name in a.choreography.rest:
        np.testing.assert_array_equal(a.choreography.rest[name], b.choreography.rest[name])
    assert a.duration == b.duration != c.duration
    assert not np.allclose(a.choreography.rest["block"], c.choreography.rest["block"])


def test_oracle_boxes_match_the_script(tmp_path):
    """The SDF models and the script's sizes agree: at t=0 the oracle's boxes are the
    choreography's boxes (the table's top at z = 0)."""
    import numpy as np
    from pydrake.systems.analysis import Simulator

    from esec_drake.diagrams.block_world import build_block_world, load_scenario
    world = build_block_world(load_scenario(SCENARIO, perception="oracle"))
    sim = Simulator(world.diagram)
    sim.Initialize()
    rel = world.chain.relations
    obs = rel.get_input_port(0).Eval(rel.GetMyContextFromRoot(sim.get_context()))
    want = world.action.choreography.boxes(world.action.names, 0.0)
    for i, name in enumerate(obs.names):
        if obs.visible[i]:
            np.testing.assert_allclose(obs.boxes[i], want[i], atol=1e-9, err_msg=name)


def test_scene_recording_and_svg(tmp_path):
    record, svg = tmp_path / "hide.html", tmp_path / "d.svg"
    run = simulate_scene("hide", 0, "oracle", record=str(record), svg=str(svg))
    assert record.stat().st_size > 100_000 and "<html" in record.read_text()[:2000].lower()
    drawn = svg if svg.exists() else svg.with_suffix(".dot")
    assert "esec_accumulator" in drawn.read_text()
    assert run.sim_time > 10

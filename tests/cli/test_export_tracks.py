"""`esec encode --scene NAME --export-tracks OUT.json`: the scene as the perception saw it,
an esec-tracks/1 file that encodes back to the scene's own chain (oracle); and the shipped
example tracks file, examples/hide.tracks.json, which gives the hide ESEC."""
import json
import os

import pytest

from esec_drake.cli.encode import main
from esec_drake.perception.tracks_file import load_tracks
from esec_drake.resources import reference_file, scene_file

EXAMPLE = scene_file("examples/hide.tracks.json")


def export_and_encode_back(tmp_path, scene, *extra):
    tracks, scene_json, back_json = (tmp_path / f"{scene}.tracks.json",
                                     tmp_path / f"{scene}_scene.json", tmp_path / f"{scene}_back.json")
    assert main(["--scene", scene, "--perception", "oracle", "--export-tracks", str(tracks),
                 "--json", str(scene_json), *extra]) == 0
    assert main([str(tracks), "--json", str(back_json)]) == 0
    return (load_tracks(tracks), json.loads(scene_json.read_text()),
            json.loads(back_json.read_text()))


def test_hide_export_encodes_to_the_scenes_chain(tmp_path, capsys):
    tracks, scene, back = export_and_encode_back(tmp_path, "hide")
    assert back == scene and len(scene["columns"]) == 8
    assert tracks.names == ("hand", "table", "cover", "block", "distractor")
    assert tracks.kinds == ("hand", "ground", "object", "object", "object")
    assert tracks.fps == 30.0 and tracks.times[0] == 0.0
    assert tracks.times[1] == pytest.approx(1 / 30, abs=1e-12)    # exact times, 30 Hz
    # the block is hidden under the cover: frames without its box
    assert not tracks.visible[:, tracks.names.index("block")].all()
    # the scene camera looks along +y (sequences/scenes/block_world.yaml)
    assert tracks.view.right == pytest.approx((1, 0, 0)) and tracks.view.up == (0, 0, 1)
    log = capsys.readouterr().err     # what was written is said on the log (stderr)
    assert f"wrote {tmp_path / 'hide.tracks.json'}: esec-tracks/1" in log, log


def test_a_splitting_action_exports_its_destroyed_marks(tmp_path):
    tracks, scene, back = export_and_encode_back(tmp_path, "cut")
    assert back == scene
    assert tracks.destroyed.any() and not tracks.destroyed[0].any()
    assert any("X" in column["tn"] for column in scene["columns"])


def test_shipped_example_is_the_hide_scene_rounded_to_a_tenth_of_a_millimetre(tmp_path):
    """The example is what the README's command writes today; when the hide's choreography
    changes, regenerate it: esec encode --scene hide --variant 0 --perception oracle
    --export-tracks sequences/examples/hide.tracks.json --export-decimals 4"""
    out = tmp_path / "hide.tracks.json"
    assert main(["--scene", "hide", "--variant", "0", "--perception", "oracle",
                 "--export-tracks", str(out), "--export-decimals", "4"]) == 0
    assert out.read_text() == open(EXAMPLE).read()
    assert os.path.getsize(EXAMPLE) < 200_000


def test_shipped_example_gives_the_hide_esec(tmp_path, monkeypatch, capsys):
    """Found by its name from any directory; Figure 1's T/N sub-table, and hide predicted
    by C5 (the figure's C4; ours one column later, issue 12)."""
    monkeypatch.chdir(tmp_path)
    assert main(["examples/hide.tracks.json", "--predict", "--json", "out.json"]) == 0
    data = json.loads((tmp_path / "out.json").read_text())
    with open(reference_file("figure1_hide_esec.json")) as f:
        figure1 = json.load(f)
    assert [c["tn"] for c in data["columns"]] == [c["tn"] for c in figure1["columns"]]
    assert data["roles"]["1"] == "cover" and data["roles"]["2"] == "block"
    assert data["prediction"]["action"] == "hide" and data["prediction"]["column"] <= 5
    assert "prediction (ESEC): hide at column C" in capsys.readouterr().out


@pytest.mark.parametrize("args,named", [
    (["EXAMPLE", "--export-tracks", "OUT"], "--export-tracks needs --scene"),
    (["--scene", "hide", "--export-decimals", "4"], "--export-decimals needs --export-tracks"),
    (["--scene", "hide", "--export-tracks", "OUT", "--export-decimals", "12"], "0..9"),
    (["--scene", "hide", "--export-tracks", "DIR"], "is a directory"),
])
def test_bad_export_options_are_refused_before_the_simulation(tmp_path, capsys, monkeypatch,
                                                              args, named):
    import esec_drake.diagrams.block_world as block_world

    def refuse(*a, **k):
        raise AssertionError("simulated for bad input")
    monkeypatch.setattr(block_world, "simulate_scene", refuse)
    given = {"EXAMPLE": EXAMPLE, "OUT": str(tmp_path / "t.json"), "DIR": str(tmp_path)}
    assert main([given.get(a, a) for a in args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and named in err
    assert not (tmp_path / "t.json").exists()


@pytest.mark.camera
def test_camera_export_has_the_cameras_boxes(tmp_path):
    out = tmp_path / "hide_camera.tracks.json"
    assert main(["--scene", "hide", "--perception", "camera", "--export-tracks", str(out)]) == 0
    tracks = load_tracks(out)
    oracle = load_tracks(EXAMPLE)
    assert tracks.names == oracle.names and tracks.frame_count == oracle.frame_count
    hand = tracks.names.index("hand")
    seen = tracks.visible[:, hand] & oracle.visible[:, hand]
    # segmented boxes: near the oracle's, not equal to them
    error = abs(tracks.boxes[seen, hand] - oracle.boxes[seen, hand]).max()
    assert 0 < error < 0.03

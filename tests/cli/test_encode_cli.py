"""`python -m sequences.encode`: tracks in, Figure-1 table and esec/1 JSON out; bad input
is exit status 2 with one line on stderr naming file, frame and field, and no output."""
import json
import subprocess
import sys

import pytest

from esec_drake.cli.encode import main
from tests.tracks_helpers import hide_tracks_file

GOOD_FRAME = {"t": 0.0, "boxes": {"hand": [0.1, 0.2, 0.5, 0.18, 0.28, 0.58],
                                  "table": [-0.5, -0.5, -0.02, 0.5, 0.5, 0.0],
                                  "cup": [0.0, 0.0, 0.0, 0.06, 0.06, 0.08]}}


def tracks_doc(frames=None, **top):
    doc = {"format": "esec-tracks/1", "fps": 30, "units": "m",
           "view": {"right": [1, 0, 0], "forward": [0, 1, 0], "up": [0, 0, 1]},
           "objects": [{"id": "hand", "kind": "hand"}, {"id": "table", "kind": "ground"},
                       {"id": "cup", "kind": "object"}],
           "frames": frames if frames is not None else [GOOD_FRAME]}
    doc.update(top)
    return doc


def test_tracks_to_table_and_json(tmp_path, capsys):
    path, out = hide_tracks_file(tmp_path), tmp_path / "out" / "esec.json"
    assert main([str(path), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "R1  H,1" in printed and "R30 3,G" in printed and "8 columns" in printed
    data = json.loads(out.read_text())
    assert data["format"] == "esec/1" and len(data["columns"]) == 8
    for col in data["columns"]:
        assert len(col["tn"]) == len(col["ssr"]) == len(col["dsr"]) == 10
        assert "" not in col["tn"] + col["ssr"] + col["dsr"]
    assert data["columns"][0]["t"] == pytest.approx(100.0)        # the file's clock
    assert 11 < data["tot"] < 16
    assert data["roles"]["1"] == "cover" and data["roles"]["2"] == "block"


def test_sec_keeps_tn_change_columns(tmp_path, capsys):
    path, out = hide_tracks_file(tmp_path), tmp_path / "sec.json"
    assert main([str(path), "--sec", "--json", str(out)]) == 0
    assert "-- SSR" not in capsys.readouterr().out
    cols = json.loads(out.read_text())["columns"]
    tns = [tuple(c["tn"]) for c in cols]
    assert len(tns) == 6 and all(a != b for a, b in zip(tns, tns[1:]))


BAD = [
    ("not json", "{nope", None, "frames"),
    ("wrong format", json.dumps(tracks_doc(format="esec-tracks/0")), None, "format"),
    ("NaN in a box", json.dumps(tracks_doc([{"t": 0, "boxes": {**GOOD_FRAME["boxes"], "cup": [0, 0, 0, float("nan"), 1, 1]}}])), 0, "cup"),
    ("min > max", json.dumps(tracks_doc([{"t": 0, "boxes": {**GOOD_FRAME["boxes"], "cup": [0.2, 0, 0, 0.1, 1, 1]}}])), 0, "cup"),
    ("unknown id", json.dumps(tracks_doc([{"t": 0, "boxes": {**GOOD_FRAME["boxes"], "mug": [0, 0, 0, 1, 1, 1]}}])), 0, "mug"),
    ("no hand", json.dumps(tracks_doc(objects=[{"id": "table", "kind": "ground"}, {"id": "cup", "kind": "object"}], frames=[{"t": 0, "boxes": {}}])), None, "objects"),
    ("no ground", json.dumps(tracks_doc(objects=[{"id": "hand", "kind": "hand"}, {"id": "cup", "kind": "object"}], frames=[{"t": 0, "boxes": {}}])), None, "objects"),
    ("times not increasing", json.dumps(tracks_doc([GOOD_FRAME, GOOD_FRAME])), 1, "t"),
]


@pytest.mark.parametrize("name,text,frame,field", BAD, ids=[b[0] for b in BAD])
def test_bad_tracks_exit_2_one_line_no_output(tmp_path, capsys, name, text, frame, field):
    path, out = tmp_path / "bad.json", tmp_path / "out.json"
    path.write_text(text)
    assert main([str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "bad.json" in err
    if frame is not None:
        assert f"frame {frame}" in err
    if name != "not json":
        assert field in err
    assert not out.exists()


def test_unknown_scene_lists_valid_ones(capsys, tmp_path):
    out = tmp_path / "o.json"
    assert main(["--scene", "hyde", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "hide" in err and "hyde" in err
    assert not out.exists()


def test_unknown_perception(capsys):
    assert main(["--scene", "hide", "--perception", "lidar"]) == 2
    err = capsys.readouterr().err
    assert "camera" in err and "oracle" in err


def test_real_interpreter_prints_no_traceback(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(tracks_doc(format="nope")))
    proc = subprocess.run([sys.executable, "-m", "sequences.encode", str(path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "Traceback" not in proc.stderr

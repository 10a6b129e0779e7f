"""`make demo` runs sequences.demo: the camera Hide, its table, the comparison with Figure 1,
then the robots' game, sequence 1 in the three modes, and its Table-2 comparison; and the
files a researcher opens afterwards. The game is played in the ESEC mode only unless
``pytest --full-demo`` (the three modes take about 6 minutes)."""
import json

import pytest

from esec_drake.cli.demo import main


@pytest.mark.camera
def test_demo_writes_table_recording_and_diagram(tmp_path, capsys, request):
    full = request.config.getoption("--full-demo")
    modes = ("none", "sec", "esec") if full else ("esec",)
    assert main(["--out", str(tmp_path)] + ([] if full else ["--modes", "esec"])) == 0
    out = capsys.readouterr().out
    # the camera sees the block go a few frames before the cover lands: one T/N column
    # more than the figure's eight (tests/block_world/test_hide_scene.py)
    assert "Figure 1: 8 columns, ours 9" in out
    assert "prediction (ESEC): hide at column" in out
    data = json.loads((tmp_path / "hide_esec.json").read_text())
    assert data["format"] == "esec/1" and len(data["columns"]) == 9
    assert (tmp_path / "hide.html").stat().st_size > 100_000
    assert (tmp_path / "hide_diagram.svg").exists() or (tmp_path / "hide_diagram.dot").exists()
    # the game: finished runs; the table prints a time for each mode played ("-" for the
    # others), and a P against the no-prediction time when that was played too
    table = out[out.index("Table 2, sequence 1"):].splitlines()
    rows = {line.split()[0]: line.split() for line in table[2:5]}
    assert set(rows) == {"none", "sec", "esec"}
    assert float(rows["esec"][1]) > 0
    assert all(rows[m][1] == "-" for m in rows if m not in modes)
    if full:
        none = float(rows["none"][1])
        for mode in ("sec", "esec"):
            assert float(rows[mode][1]) < none and rows[mode][2].startswith("(")
        assert float(rows["esec"][1]) < float(rows["sec"][1])   # ESEC predicts earlier
    for mode in modes:
        result = json.loads((tmp_path / "game" / f"sequence1_{mode}.json").read_text())
        assert result["finished"] and result["failure"] is None
        assert (tmp_path / "game" / f"sequence1_{mode}" / "timeline.png").exists()
        assert (tmp_path / "game" / f"sequence1_{mode}" / "game.html").exists()
    assert result["recognition_errors"] == [], result["recognition_errors"]

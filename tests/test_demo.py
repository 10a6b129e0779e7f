"""`make demo` runs sequences.demo: the camera Hide, its table, the comparison with Figure 1,
and the files a researcher opens afterwards."""
import json

import pytest

from sequences.demo import main


@pytest.mark.camera
def test_demo_writes_table_recording_and_diagram(tmp_path, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "T/N sub-table identical" in out and "8 columns" in out
    assert "prediction (ESEC): hide at column C4" in out
    data = json.loads((tmp_path / "hide_esec.json").read_text())
    assert data["format"] == "esec/1" and len(data["columns"]) == 8
    assert (tmp_path / "hide.html").stat().st_size > 100_000
    assert (tmp_path / "hide_diagram.svg").exists() or (tmp_path / "hide_diagram.dot").exists()

"""Every file the commands write goes through esec_drake.output_files: a symlink at an
output path is replaced by the new file and its target is left as it was. And Meshcat
recordings open framing the scene, from a server that listens on localhost only."""
import base64
import json
import os
import re
import shutil

from esec_drake.cli import chain, run
from esec_drake.cli import encode as encode_command
from esec_drake.diagrams.block_world import local_meshcat

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def links(tmp_path, names):
    """A symlink per name in tmp_path/out/, each to its own target in tmp_path/targets/."""
    (tmp_path / "out").mkdir()
    (tmp_path / "targets").mkdir()
    for name in names:
        target = tmp_path / "targets" / name
        target.write_text("precious")
        (tmp_path / "out" / name).symlink_to(target)
    return tmp_path / "out"


def assert_replaced(tmp_path, names):
    for name in names:
        path = tmp_path / "out" / name
        assert path.is_file() and not path.is_symlink(), name
        assert (tmp_path / "targets" / name).read_text() == "precious", name


def meshcat_commands(html: str) -> list[bytes]:
    """The msgpack commands a StaticHtml page replays."""
    return [base64.b64decode(b) for b in
            re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)]


def test_chain_json_and_figures_over_symlinks(tmp_path):
    names = list(chain.OUTPUTS)
    out = links(tmp_path, names)
    assert chain.main(["--draws", "20", "--out", str(out)]) == 0
    assert_replaced(tmp_path, names)
    assert json.loads((out / "chain.json").read_text())["draws"] == 20


def test_chain_refuses_an_out_it_cannot_write_before_the_work(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert chain.main(["--draws", "20", "--out", str(tmp_path / "file")]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_game_timeline_over_a_symlink(tmp_path):
    out = links(tmp_path, ["timeline.png"])
    result = {"sequence": 1, "mode": "none", "completion_time": None, "P": None,
              "sim_time": 5.0, "actions": [{"name": "hide", "agent": "left", "start": 0.5,
                                            "end": 4.0, "predicted": None, "predicted_at": None}]}
    run.plot_timeline(result, str(out / "timeline.png"))
    assert_replaced(tmp_path, ["timeline.png"])


def test_scene_recording_diagram_chain_and_tracks_over_symlinks(tmp_path):
    names = ["hide.html", "hide.svg", "hide.json", "hide.tracks.json"]
    out = links(tmp_path, names)
    assert encode_command.main([
        "--scene", "hide", "--perception", "oracle", "--record", str(out / "hide.html"),
        "--svg", str(out / "hide.svg"), "--json", str(out / "hide.json"),
        "--export-tracks", str(out / "hide.tracks.json")]) == 0
    if shutil.which("dot") is None:      # without graphviz the Diagram is written as .dot
        names.remove("hide.svg")
        assert (out / "hide.dot").read_text().startswith("digraph")
    else:
        assert "<svg" in (out / "hide.svg").read_text()
    assert_replaced(tmp_path, names)
    commands = meshcat_commands((out / "hide.html").read_text())
    # the viewer's camera is set and looks at the table's centre, the world origin
    assert any(b"set_target" in c for c in commands)
    assert any(b"/Cameras/default/rotated/<object>" in c and b"position" in c for c in commands)


def test_robot_cell_recording_over_a_symlink(tmp_path):
    from esec_drake.diagrams.robot_cell import save_recording

    class Visualizer:      # what save_recording asks of a MeshcatVisualizer
        def StopRecording(self):
            pass

        def PublishRecording(self):
            pass
    out = links(tmp_path, ["game.html"])
    save_recording(Visualizer(), local_meshcat(), str(out / "game.html"))
    assert_replaced(tmp_path, ["game.html"])


def test_meshcat_listens_on_localhost_only():
    meshcat = local_meshcat()
    assert meshcat.web_url().startswith("http://localhost:")


def test_every_meshcat_of_the_commands_is_the_local_one():
    made = []
    for folder in ("diagrams", "sequences"):
        for name in sorted(os.listdir(os.path.join(REPO, folder))):
            if name.endswith(".py"):
                with open(os.path.join(REPO, folder, name)) as f:
                    made += [(name, line.strip()) for line in f if "Meshcat(" in line]
    assert made == [("block_world.py", 'return Meshcat(MeshcatParams(host="localhost"))')]


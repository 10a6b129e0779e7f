"""Integration: the two robots play Table 2's sequence 3 in ESEC mode in one Diagram
(diagrams/robot_game.py; sequence 1 in all three modes is make demo's, tests/test_demo.py),
and the run command's bad input."""

import pytest

from esec_drake.cli import run as run_command
from esec_drake.resources import scene_file

SEQUENCE1 = scene_file("sequence1.yaml")
SEQUENCE3 = scene_file("sequence3.yaml")


@pytest.mark.camera
@pytest.mark.slow
def test_sequence3_esec_chains_every_action_on_its_prediction(tmp_path):
    result = run_command.run(SEQUENCE3, "esec", json_path=str(tmp_path / "game.json"))
    assert result["finished"] and result["failure"] is None, result["failure"]
    assert result["recognition_errors"] == []
    actions = result["actions"]
    assert [a["name"] for a in actions] == ["put_on_top", "shake", "take_down", "hide", "push"]
    assert [a["agent"] for a in actions] == ["left", "right"] * 2 + ["left"]
    for k, a in enumerate(actions):
        assert a["predicted"] == a["name"], a
        assert a["start"] < a["predicted_at"] < a["end"]
        if k + 1 < len(actions):   # the next starts on the prediction, or when its agent is free
            nxt = actions[k + 1]
            own_previous_end = actions[k - 1]["end"] if k >= 1 else 0.0
            assert nxt["start"] == pytest.approx(max(a["predicted_at"], own_previous_end), abs=0.05)
    assert result["completion_time"] < result["no_prediction_time"]
    assert result["P"] > 20.0
    assert (tmp_path / "game.json").exists()


def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path):
    assert run_command.main([str(tmp_path / "missing.yaml")]) == 2
    assert run_command.main([SEQUENCE1, "--mode", "fast"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "no such sequence file" in err[0]
    assert "--mode: invalid choice: 'fast'" in err[1], err


def test_an_unknown_class_set_is_bad_input(capsys, tmp_path):
    scenario = tmp_path / "sequence.yaml"
    scenario.write_text(open(SEQUENCE1).read().replace("predict_among: library",
                                                       "predict_among: everything"))
    assert run_command.main([str(scenario)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "library, remaining" in err[0]


def test_the_timeline_draws_a_wrong_prediction(tmp_path):
    actions = [{"name": "hide", "agent": "left", "start": 0.5, "end": 18.0,
                "predicted": "uncover", "predicted_at": 8.0},
               {"name": "shake", "agent": "right", "start": 8.0, "end": 25.0,
                "predicted": None, "predicted_at": None}]
    result = {"sequence": 1, "mode": "sec", "actions": actions, "completion_time": 24.5,
              "P": 30.0, "sim_time": 25.5}
    path = tmp_path / "timeline.png"
    run_command.plot_timeline(result, str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_output_path_that_cannot_be_written_is_bad_input(capsys, tmp_path):
    """Refused before the game is simulated (seconds), not after it (minutes)."""
    (tmp_path / "file").write_text("x")
    assert run_command.main([SEQUENCE1, "--json", str(tmp_path)]) == 2
    assert run_command.main([SEQUENCE1, "--record", str(tmp_path / "file" / "game.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "is a directory" in err[0] and "not a directory" in err[1]

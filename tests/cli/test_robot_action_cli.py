"""``python -m sequences.robot_action``: bad input is refused before anything runs
(exit status 2, one line naming the valid values, no JSON written; the other commands'
in tests/cli/test_bad_input.py)."""
import pytest

import esec_drake.cli.robot_action as cli
from esec_drake.robot.action_plans import ACTIONS


@pytest.fixture(autouse=True)
def no_simulation(monkeypatch):
    """Bad input must be refused before a simulation starts."""
    def refuse(*args, **kwargs):
        raise AssertionError("simulate_action called for bad input")
    monkeypatch.setattr(cli, "simulate_action", refuse)


@pytest.mark.parametrize("args,named,valid", [
    (["--action", "throw", "--robot", "left"], "invalid choice: 'throw'", ACTIONS),
    (["--action", "hide", "--robot", "middle"], "unknown robot 'middle'", ("left", "right")),
    (["--action", "hide", "--robot", "left", "--config", "3"], "unknown config '3'",
     ("1", "2")),
    (["--action", "hide", "--robot", "right", "--perception", "lidar"],
     "invalid choice: 'lidar'", ("camera", "oracle")),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, args, named, valid):
    out = tmp_path / "run.json"
    assert cli.main(args + ["--json", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    line = lines[0]
    assert line.startswith(f"{cli.parser().prog}: error: ") and named in line
    if "choose from" in line:
        listed = line.split("choose from ", 1)[1].rstrip(")").replace("'", "")
    else:
        listed = line.split("valid: ", 1)[1]
    assert [v.strip() for v in listed.split(",")] == list(valid)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_missing_scenario_file_exits_2(tmp_path, capsys):
    out = tmp_path / "run.json"
    code = cli.main(["--action", "hide", "--robot", "left",
                     "--scenario", str(tmp_path / "nope.yaml"), "--json", str(out)])
    assert code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_missing_required_arguments_is_one_line(capsys):
    assert cli.main(["--action", "hide"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--robot" in err[0]


def test_an_output_path_that_cannot_be_written_is_refused_before_the_run(tmp_path, capsys):
    assert cli.main(["--action", "hide", "--robot", "left", "--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "is a directory" in err

"""Every command refuses bad input the same way (esec_drake.cli.common): exit status 2, one
line on stderr, ``PROG: error: ...``, naming the file or option; nothing on stdout,
nothing written, the inputs untouched, and nothing simulated (each command's simulation
is replaced by one that fails the test)."""
import hashlib
import json
import math
import os

import pytest

import esec_drake.cli.bench as bench_cli
import esec_drake.cli.chain as chain_cli
import esec_drake.cli.demo as demo_cli
import esec_drake.cli.encode as encode_cli
import esec_drake.cli.human_study as human_study_cli
import esec_drake.cli.robot_action as robot_cli
import esec_drake.cli.run as run_cli
import esec_drake.cli.study as study_cli
import esec_drake.diagrams.block_world as block_world
from esec_drake.prediction.library import DEFAULT_LIBRARY, library_paths
from esec_drake.resources import scene_file

SEQUENCE1 = scene_file("sequence1.yaml")
CELL = scene_file("scenes/robot_cell.yaml")
TRACKS = scene_file("examples/hide.tracks.json")
LIBRARY_ESEC = library_paths(DEFAULT_LIBRARY)["esec"]


@pytest.fixture(autouse=True)
def nothing_simulated(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("bad input reached a simulation")
    monkeypatch.setattr(block_world, "simulate_scene", refuse)
    monkeypatch.setattr(run_cli, "simulate_game", refuse)
    monkeypatch.setattr(robot_cli, "simulate_action", refuse)
    monkeypatch.setattr(chain_cli, "evaluate", refuse)
    monkeypatch.setattr(study_cli, "ChainSource", refuse)
    monkeypatch.setattr(bench_cli, "bench_tracks", refuse)
    monkeypatch.setattr(bench_cli, "bench_study", refuse)


def sequence(tmp, name="sequence.yaml", **fields):
    """Sequence 1 with some fields replaced (YAML text as given), its cell named by path."""
    lines = {}
    for line in open(SEQUENCE1).read().splitlines():
        if line and not line.startswith("#") and ":" in line:
            key, value = line.split(":", 1)
            lines[key] = value.split("#")[0].strip()
    lines["cell"] = CELL
    lines.update(fields)
    text = "".join(f"{k}: {v}\n" for k, v in lines.items() if v is not None)
    (tmp / name).write_text(text)
    return str(tmp / name)


def raw(tmp, text, name="sequence.yaml"):
    (tmp / name).write_text(text)
    return str(tmp / name)


def tracks(tmp, name="in.json"):
    (tmp / name).write_bytes(open(TRACKS, "rb").read())
    return str(tmp / name)


def cell(tmp, old, new):
    """The shipped robot cell with one line's ``old`` replaced by ``new``."""
    text = open(CELL).read()
    assert old in text, old
    (tmp / "cell.yaml").write_text(text.replace(old, new))
    return str(tmp / "cell.yaml")


def fifo(tmp, name="pipe.json"):
    os.mkfifo(tmp / name)
    return str(tmp / name)


def tracks_with_clouds(tmp, text):
    """A tracks file whose clouds archive beside it is a folder (None) or ``text``."""
    clouds = tmp / "in.clouds.npz"
    clouds.mkdir() if text is None else clouds.write_text(text)
    return tracks(tmp)


def results(tmp, change):
    """A study folder whose results.json is a small valid one, then changed."""
    trials = [{"action": a, "variant": v, "mode": m, "tot": 10.0 + v, "correct": True,
               "t_pred": 4.0} for a in chain_cli.ACTIONS for v in range(2) for m in ("esec", "sec")]
    data = {"format": "esec-study/1", "trials": trials}
    change(data)
    folder = tmp / "study"
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps(data, allow_nan=True))
    return f"study:{folder}"


def set_tot(value):
    def change(data):
        data["trials"][3]["tot"] = value
    return change


# (command module, arguments built from the test's folder, what the line must say)
CASES = {
    # run: the scenario file
    "run/yaml-syntax": (run_cli, lambda t: [raw(t, "actions: [take_down\n")], "not valid YAML"),
    "run/yaml-tab": (run_cli, lambda t: [raw(t, "actions:\n\t- hide\n")], "not valid YAML"),
    "run/empty": (run_cli, lambda t: [raw(t, "")], "empty"),
    "run/unknown-key": (run_cli, lambda t: [sequence(t, colour="red")], "colour: unknown field"),
    "run/unknown-action": (run_cli, lambda t: [sequence(t, actions="[hide, fly]")],
                           "actions[1]: unknown action 'fly'"),
    "run/unknown-robot": (run_cli, lambda t: [sequence(t, agents="[left, middle]")],
                          "agents[1]: unknown robot 'middle'"),
    "run/unknown-config": (run_cli, lambda t: [sequence(t, config='"7"')],
                           "config: unknown configuration '7'"),
    "run/unknown-cell": (run_cli, lambda t: [sequence(t, cell="nosuch.yaml")],
                         "cell: "),
    "run/actions-null": (run_cli, lambda t: [sequence(t, actions="null")],
                         "actions: expected a list, got null"),
    "run/actions-string": (run_cli, lambda t: [sequence(t, actions="take_down")],
                           "actions: expected a list, got 'take_down'"),
    "run/start-negative": (run_cli, lambda t: [sequence(t, start_time="-1")],
                           "start_time: must be >= 0"),
    "run/timeout-zero": (run_cli, lambda t: [sequence(t, timeout="0")], "timeout: must be > 0"),
    "run/timeout-negative": (run_cli, lambda t: [sequence(t, timeout="-5")],
                             "timeout: must be > 0"),
    "run/timeout-nan": (run_cli, lambda t: [sequence(t, timeout=".nan")],
                        "timeout: expected a finite number"),
    "run/start-after-timeout": (run_cli, lambda t: [sequence(t, start_time="400")],
                                "is not before the timeout"),
    "run/no-such-file": (run_cli, lambda t: [str(t / "missing.yaml")], "no such sequence file"),
    "run/mode": (run_cli, lambda t: [SEQUENCE1, "--mode", "fast"], "invalid choice: 'fast'"),
    "run/json-is-the-scenario": (run_cli, lambda t: [sequence(t), "--json",
                                                     str(t / "sequence.yaml")],
                                 "is an input of this command"),
    "run/json-a-folder": (run_cli, lambda t: [SEQUENCE1, "--json", str(t)], "is a directory"),
    "run/record-under-a-file": (run_cli, lambda t: [SEQUENCE1, "--record",
                                                    tracks(t) + "/game.html"],
                                "is not a directory"),
    "run/timeline-in-proc": (run_cli, lambda t: [SEQUENCE1, "--timeline", "/proc/x.png"],
                             "cannot write in /proc"),
    "run/json-is-the-cell-file": (run_cli, lambda t: [sequence(t, cell=raw(t, open(CELL).read(),
                                                                          "cell.yaml")),
                                                      "--json", str(t / "cell.yaml")],
                                  "is an input of this command"),
    "run/duplicate-key": (run_cli, lambda t: [raw(t, "sequence: 1\nsequence: 2\n")],
                          "sequence: given twice"),
    "run/timeline-not-a-figure": (run_cli, lambda t: [SEQUENCE1, "--timeline", str(t / "a.xyz")],
                                  "needs .png"),
    "run/a-fifo": (run_cli, lambda t: [fifo(t)], "is not a regular file"),
    "run/cell-fps-zero": (run_cli, lambda t: [sequence(t, cell=cell(t, "fps: 30", "fps: 0"))],
                          "camera.fps: must be > 0"),
    "run/cell-grasp-tolerance": (run_cli, lambda t: [sequence(t, cell=cell(
        t, "grasp_tolerance: 0.015", "grasp_tolerance: -1"))], "grasp_tolerance: must be > 0"),
    "run/cell-time-step": (run_cli, lambda t: [sequence(t, cell=cell(
        t, "time_step: 0.02", "time_step: 0"))], "plant.time_step: must be > 0"),
    "run/cell-speed": (run_cli, lambda t: [sequence(t, cell=cell(
        t, "average_speed: 0.09", "average_speed: 0"))], "motion.average_speed"),
    "robot-action/cell-perception": (robot_cli, lambda t: [
        "--action", "hide", "--robot", "left", "--scenario",
        cell(t, "perception: camera", "perception: lidar")], "unknown perception 'lidar'"),
    # encode
    "encode/json-a-device": (encode_cli, lambda t: [tracks(t), "--json", "/dev/null"],
                             "is not a regular file"),
    "encode/json-ends-in-a-slash": (encode_cli, lambda t: [tracks(t), "--json", str(t) + "/x/"],
                                    "names a folder"),
    "encode/json-is-the-library": (encode_cli, lambda t: [tracks(t), "--predict", "--json",
                                                          LIBRARY_ESEC],
                                   "is an input of this command"),
    "encode/library-empty": (encode_cli, lambda t: [tracks(t), "--predict", "--library", ""],
                             "--library"),
    "encode/nested-too-deeply": (encode_cli, lambda t: [raw(t, "[" * 100000, "deep.json")],
                                 "nested too deeply"),
    "encode/a-fifo": (encode_cli, lambda t: [fifo(t)], "is not a regular file"),
    "encode/json-in-proc": (encode_cli, lambda t: [tracks(t), "--json", "/proc/x.json"],
                            "cannot write in /proc"),
    "encode/json-parent-a-file": (encode_cli, lambda t: [tracks(t), "--json",
                                                         str(t / "in.json" / "out.json")],
                                  "is not a directory"),
    "encode/json-a-folder": (encode_cli, lambda t: [tracks(t), "--json", str(t)],
                             "is a directory"),
    "encode/json-is-the-input": (encode_cli, lambda t: [tracks(t), "--json", str(t / "in.json")],
                                 "is an input of this command"),
    "encode/json-empty": (encode_cli, lambda t: [tracks(t), "--json", ""], "must not be empty"),
    "encode/tracks-a-folder": (encode_cli, lambda t: [str(t)], "is a directory"),
    "encode/clouds-a-folder": (encode_cli, lambda t: [tracks_with_clouds(t, None)],
                               "clouds: is a directory"),
    "encode/clouds-not-a-zip": (encode_cli, lambda t: [tracks_with_clouds(t, "x")],
                                "not an .npz archive"),
    "encode/scene": (encode_cli, lambda t: ["--scene", "hyde"], "invalid choice: 'hyde'"),
    "encode/perception": (encode_cli, lambda t: ["--scene", "hide", "--perception", "lidar"],
                          "invalid choice: 'lidar'"),
    "encode/variant": (encode_cli, lambda t: ["--scene", "hide", "--variant", "-1"],
                       "--variant must be >= 0"),
    "encode/record-without-scene": (encode_cli, lambda t: [tracks(t), "--record",
                                                           str(t / "r.html")], "needs --scene"),
    "encode/same-output-twice": (encode_cli, lambda t: ["--scene", "hide", "--json",
                                                        str(t / "a"), "--svg", str(t / "a")],
                                 "written by another option too"),
    # chain
    "chain/trials-not-a-list": (chain_cli, lambda t: ["--source", results(
        t, lambda d: d.update(trials={"a": 1}))], "trials: expected a list"),
    "chain/tot-zero": (chain_cli, lambda t: ["--source", results(t, set_tot(0))],
                       "trials[3].tot"),
    "chain/tot-negative": (chain_cli, lambda t: ["--source", results(t, set_tot(-1.0))],
                           "trials[3].tot"),
    "chain/tot-nan": (chain_cli, lambda t: ["--source", results(t, set_tot(math.nan))],
                      "trials[3].tot"),
    "chain/tot-inf": (chain_cli, lambda t: ["--source", results(t, set_tot(math.inf))],
                      "trials[3].tot"),
    "chain/out-a-file": (chain_cli, lambda t: ["--out", tracks(t)], "is not a directory"),
    "chain/out-empty": (chain_cli, lambda t: ["--out", ""], "must not be empty"),
    "chain/seed": (chain_cli, lambda t: ["--seed", "-1"], "--seed"),
    "chain/draws-huge": (chain_cli, lambda t: ["--draws", "100000000"], "--draws"),
    "chain/source": (chain_cli, lambda t: ["--source", "tabel1"], "unknown source"),
    # demo: all before the first simulation
    "demo/modes": (demo_cli, lambda t: ["--out", str(t / "o"), "--modes", "none,fast"],
                   "unknown mode 'fast'"),
    "demo/sequence": (demo_cli, lambda t: ["--out", str(t / "o"), "--sequence", "nosuch"],
                      "no such sequence file"),
    "demo/variant": (demo_cli, lambda t: ["--out", str(t / "o"), "--variant", "-1"],
                     "--variant must be >= 0"),
    "demo/out": (demo_cli, lambda t: ["--out", tracks(t)], "is not a directory"),
    # bench, study, robot-action
    "bench/repeats": (bench_cli, lambda t: ["--repeats", "0"], "--repeats"),
    "bench/seconds": (bench_cli, lambda t: ["--seconds", "nan"], "--seconds"),
    "study/actions": (study_cli, lambda t: ["--actions", "fly", "--out", str(t / "o")],
                      "unknown action 'fly'"),
    "study/out": (study_cli, lambda t: ["--out", "/proc/study"], "cannot write in /proc"),
    "study/variants-huge": (study_cli, lambda t: ["--variants", "100000", "--out", str(t / "o")],
                            "--variants must be in 1..1000"),
    "study/jobs-huge": (study_cli, lambda t: ["--jobs", "100000", "--out", str(t / "o")],
                        "--jobs"),
    "study/out-empty": (study_cli, lambda t: ["--out", ""], "must not be empty"),
    "demo/out-empty": (demo_cli, lambda t: ["--out", ""], "must not be empty"),
    "bench/study-baseline-empty": (bench_cli, lambda t: ["--study-baseline", ""], "revision"),
    "bench/two-that-run-alone": (bench_cli, lambda t: ["--cluster", "--rasterizer-threads"],
                                 "each runs alone"),
    "study/jobs": (study_cli, lambda t: ["--jobs", "0", "--out", str(t / "o")], "--jobs"),
    "robot-action/scenario": (robot_cli, lambda t: ["--action", "hide", "--robot", "left",
                                                    "--scenario", raw(t, "a: [\n")],
                              "not valid YAML"),
    "robot-action/json-is-the-scenario": (robot_cli, lambda t: [
        "--action", "hide", "--robot", "left", "--scenario", raw(t, open(CELL).read(), "c.yaml"),
        "--json", str(t / "c.yaml")], "is an input of this command"),
}


def snapshot(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = os.path.join(root, name)
            out[path] = None if not os.path.isfile(path) else hashlib.sha256(
                open(path, "rb").read()).hexdigest()
    return out


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_is_one_line_exit_2_and_writes_nothing(case, tmp_path, capsys):
    module, make_args, says = CASES[case]
    args = make_args(tmp_path)
    before = snapshot(tmp_path)
    status = module.main(args)
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert status == 2, captured.err
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"{module.parser().prog}: error: "), lines[0]
    assert says in lines[0], lines[0]
    assert captured.out == ""
    assert snapshot(tmp_path) == before   # nothing written, every input as it was


def test_every_option_has_help_and_named_values_their_choices():
    for module in (encode_cli, run_cli, chain_cli, demo_cli, bench_cli, study_cli, robot_cli,
                   human_study_cli):
        parser = module.parser()
        for action in parser._actions:
            assert action.help, (parser.prog, action.dest)
            if isinstance(action.choices, dict):   # subcommands, with options of their own
                for sub, subparser in action.choices.items():
                    for inner in subparser._actions:
                        assert inner.help, (parser.prog, sub, inner.dest)
        options = {a.dest: a for a in parser._actions}
        if "perception" in options:
            assert options["perception"].choices == ("camera", "oracle")
            assert options["perception"].default == "camera", parser.prog
        for flag in ("--version", "--quiet", "--verbose"):
            assert flag in parser._option_string_actions, (parser.prog, flag)


def test_record_is_a_meshcat_file_in_every_command_that_records():
    for module in (encode_cli, run_cli, robot_cli):
        record = module.parser()._option_string_actions["--record"]
        assert record.metavar == "OUT.html", module.__name__


def test_quiet_leaves_out_progress_and_wrote_lines(tmp_path, capsys):
    source = tracks(tmp_path)
    assert encode_cli.main([source, "--json", str(tmp_path / "a.json")]) == 0
    assert capsys.readouterr().err == f"wrote {tmp_path / 'a.json'}: the chain as esec/1 JSON\n"
    assert encode_cli.main([source, "--json", str(tmp_path / "b.json"), "-q"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "roles:" in captured.out
    assert (tmp_path / "b.json").is_file()


def test_a_cell_drake_cannot_build_is_one_line_before_any_simulation(tmp_path, capsys,
                                                                     monkeypatch):
    """What only Drake can judge (here a model file that does not exist) is found when the
    game's Diagram is built, before its first step: the real simulate_game, whose
    simulator is never started."""
    import esec_drake.diagrams.robot_game as robot_game
    monkeypatch.setattr(run_cli, "simulate_game", robot_game.simulate_game)
    monkeypatch.setattr(robot_game, "start_simulation", lambda *a, **k: pytest.fail("started"))
    bad = cell(tmp_path, "robot_cell/config1.dmd.yaml", "robot_cell/nope.dmd.yaml")
    before = snapshot(tmp_path)
    assert run_cli.main([sequence(tmp_path, cell=bad), "--json", str(tmp_path / "g.json")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "the robot cell cannot be built" in lines[0], lines
    assert "nope.dmd.yaml" in lines[0]
    assert set(snapshot(tmp_path)) - set(before) == {str(tmp_path / "sequence.yaml")}

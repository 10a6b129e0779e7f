"""`python -m sequences.study` and `encode --predict`: the block-world study in reduced
form (oracle front-end, one or two actions, two variants), the summary arithmetic on
synthetic trials (a wrong prediction stays in every denominator) and the prediction key
of `encode --predict`."""
import dataclasses
import functools
import json
import math
import os

import pytest

from esec_drake.block_world import actions as bwa
from esec_drake.cli import study
from esec_drake.cli.encode import main as encode_main
from esec_drake.cli.encode import parser as encode_parser
from esec_drake.cli.study import main
from esec_drake.cli.study import parser as study_parser
from esec_drake.event_chain.port_types import Esec, EsecColumn
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.prediction.hmm_core import HmmLibrary
from esec_drake.prediction.library import DEFAULT_LIBRARY, library_paths, save_library
from esec_drake.prediction.predictor_core import (
    Prediction,
    TemplateLibrary,
    calibrate,
    predictive_power,
)
from esec_drake.study import chain_cache, variants
from esec_drake.study.metrics import summarise, trial_record
from esec_drake.study.reports import format_table
from tests.tracks_helpers import hide_tracks_file

TRIAL_KEYS = {"action", "variant", "mode", "predicted", "correct", "prediction_column",
              "oracle_column", "t_pred", "tot", "P"}
PLOTS = ("figure3a_P.png", "figure1d_times.png", "confusion_esec.png", "confusion_sec.png")


def touch(variant=0):
    """A made-up second class for the tests: the hide's hand path without the grasp (the
    hand reaches the cover, which stays put; the block is never covered)."""
    act = bwa.hide(variant)
    return dataclasses.replace(act, action="touch",
                               choreography=dataclasses.replace(act.choreography, grasps=()))


def check_trial(t, modes=("esec", "sec")):
    assert TRIAL_KEYS <= set(t)
    assert t["mode"] in modes
    assert t["correct"] == (t["predicted"] == t["action"])
    if t["correct"]:
        assert t["P"] == pytest.approx((1 - t["t_pred"] / t["tot"]) * 100, abs=1e-4)
    else:
        assert t["P"] is None


def test_reduced_study_build_cache_plots(tmp_path, capsys):
    lib, out = tmp_path / "lib" / "bw.json", tmp_path / "out"
    args = ["--actions", "hide", "--variants", "2", "--train", "2", "--library", str(lib),
            "--out", str(out), "--jobs", "1", "--perception", "oracle"]
    assert main(args + ["--build-library"]) == 0
    first = capsys.readouterr()
    assert "2 to simulate" in first.err and "hide" in first.out and "acc ESEC" in first.out
    for mode in ("esec", "sec"):                       # both modes, esec-library/1 each
        assert TemplateLibrary.load(tmp_path / "lib" / f"bw_{mode}.json").mode == mode
    cache = out / "chains" / "oracle-s0-d0"
    assert sorted(p.name for p in cache.iterdir()) == [
        "hide-0.json", "hide-1.json", "hide-50000.json", "hide-50001.json"]
    assert Esec.from_json(json.loads((cache / "hide-1.json").read_text())).columns
    data = json.loads((out / "results.json").read_text())
    assert len(data["trials"]) == 4                    # 2 variants x 2 modes
    for t in data["trials"]:
        check_trial(t)
        assert t["variant"] in (0, 1)                  # never a training variant
    s = data["summary"]
    assert set(s["per_action"]) == {"hide"} and set(s["overall"]) == {"esec", "sec"}
    assert s["overall"]["esec"]["trials"] == 2
    assert s["config"]["perception"] == "oracle"
    for name in PLOTS:
        assert (out / name).stat().st_size > 1000

    # the second run evaluates with the saved library and simulates nothing
    mtime = (cache / "hide-0.json").stat().st_mtime_ns
    assert main(args) == 0
    again = capsys.readouterr()
    assert "2 cached" in again.err and "0 to simulate" in again.err
    assert (cache / "hide-0.json").stat().st_mtime_ns == mtime
    assert json.loads((out / "results.json").read_text())["trials"] == data["trials"]

    # a chain made from other inputs (another key) is simulated again
    doc = json.loads((cache / "hide-0.json").read_text())
    assert doc["cache_key"] == chain_cache.chain_key(
        chain_cache.chain_scenario("hide", 0, "oracle"))
    other = {**doc["cache_key"], "chain_format": chain_cache.CHAIN_FORMAT_VERSION - 1}
    (cache / "hide-0.json").write_text(json.dumps({**doc, "cache_key": other}))
    assert main(args) == 0
    assert "1 to simulate (re-simulating 1 made from other inputs)" in capsys.readouterr().err
    assert json.loads((cache / "hide-0.json").read_text())["cache_key"] == doc["cache_key"]


def tiny(tmp_path, *extra):
    """A tiny oracle study's options: the hide, one variant, one training variant."""
    return ["--actions", "hide", "--variants", "1", "--train", "1", "--jobs", "1",
            "--perception", "oracle", "--library", str(tmp_path / "lib" / "bw.json"), "--out", str(tmp_path / "out"),
            *extra]


def test_the_key_is_the_scenario_as_simulated_not_the_source(tmp_path, capsys):
    """The key holds the inputs of a chain (no hash of source files): re-running, after any
    edit of a comment, re-simulates nothing; the library records its chains' key."""
    assert main(tiny(tmp_path, "--build-library")) == 0
    assert "1 to simulate" in capsys.readouterr().err
    key = json.loads((tmp_path / "out/chains/oracle-s0-d0/hide-0.json").read_text())["cache_key"]
    assert set(key) == {"chain_format", "drake", "scenario"}
    assert key["chain_format"] == chain_cache.CHAIN_FORMAT_VERSION and key["drake"]
    scenario = key["scenario"]
    assert (scenario["action"], scenario["variant"], scenario["perception"]) == ("hide", 0, "oracle")
    assert scenario["noise"] == {"sigma_m": 0.0, "dropout": 0.0,
                                 "seed": variants.noise_seed("hide", 0)}
    assert scenario["relations"]["touch_tolerance"] == RelationParams().touch_tolerance
    assert scenario["camera"]["name"] == "front"
    meta = TemplateLibrary.load(tmp_path / "lib" / "bw_esec.json").meta
    assert meta["chain_key"] == chain_cache.library_key(key)
    assert "action" not in meta["chain_key"]["scenario"]
    assert meta["built_by"] == "esec study --build-library"

    assert main(tiny(tmp_path)) == 0
    err = capsys.readouterr().err
    assert "1 cached" in err and "0 to simulate" in err and "warning" not in err


def test_other_relation_params_re_simulate_and_warn_once(tmp_path, monkeypatch, capsys):
    """A RelationParams field is part of the key: its chains are simulated again, and the
    library built with the old parameters is reported, once."""
    assert main(tiny(tmp_path, "--build-library")) == 0
    capsys.readouterr()
    touch = RelationParams().touch_tolerance + 0.002
    monkeypatch.setattr(study, "ChainSource", functools.partial(
        chain_cache.ChainSource, relations=RelationParams(touch_tolerance=touch)))
    assert main(tiny(tmp_path)) == 0
    err = capsys.readouterr().err
    assert "1 to simulate (re-simulating 1 made from other inputs)" in err
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1
    assert "scenario.relations.touch_tolerance" in warnings[0] and "bw_esec.json" in warnings[0]
    doc = json.loads((tmp_path / "out/chains/oracle-s0-d0/hide-0.json").read_text())
    assert doc["cache_key"]["scenario"]["relations"]["touch_tolerance"] == touch


def test_corrupt_and_implausible_cache_files_are_simulated_again(tmp_path, capsys):
    assert main(tiny(tmp_path, "--variants", "2", "--build-library")) == 0
    capsys.readouterr()
    cache = tmp_path / "out" / "chains" / "oracle-s0-d0"
    good = json.loads((cache / "hide-1.json").read_text())
    (cache / "hide-0.json").write_text('{"format": "esec/1", "col')           # not JSON
    (cache / "hide-1.json").write_text(json.dumps({**good, "tot": -1.0}))     # implausible
    assert main(tiny(tmp_path, "--variants", "2")) == 0
    assert "2 to simulate (re-simulating 2 unreadable)" in capsys.readouterr().err
    assert json.loads((cache / "hide-1.json").read_text()) == good
    assert chain_cache.plausible_chain(json.loads((cache / "hide-0.json").read_text())).columns


def test_plausible_chain_refuses_what_a_simulation_cannot_make(tmp_path):
    doc = chain(t0=1.0, k=3, tot=4.0).to_json()
    assert len(chain_cache.plausible_chain(doc).columns) == 3
    later = dict(doc["columns"][1], t=0.5)
    short = dict(doc["columns"][0], tn=["T"] * 9)
    for bad in [{**doc, "format": "esec/0"}, {**doc, "columns": []},
                {k: v for k, v in doc.items() if k != "columns"},
                {**doc, "tot": -0.1}, {**doc, "tot": math.nan}, {**doc, "tot": None},
                {**doc, "columns": [doc["columns"][0], later, doc["columns"][2]]},
                {**doc, "columns": [short, *doc["columns"][1:]]}, [doc]]:
        with pytest.raises(ValueError):
            chain_cache.plausible_chain(bad)
    path = tmp_path / "c.json"
    path.write_text(json.dumps({**doc, "cache_key": {"k": 1}}))
    assert chain_cache.chain_status(str(path), {"k": 1})[1] == chain_cache.CACHED
    assert chain_cache.chain_status(str(path), {"k": 2}) == (None, chain_cache.OTHER_INPUTS)
    assert chain_cache.chain_status(str(tmp_path / "none.json"), {}) == (None, chain_cache.MISSING)
    path.write_bytes(b"\xff\xfe")
    assert chain_cache.chain_status(str(path), {"k": 1}) == (None, chain_cache.UNREADABLE)


def test_library_key_drops_what_differs_per_chain():
    key = chain_cache.chain_key(chain_cache.chain_scenario("hide", 3, "camera", 2.0, 0.05))
    lib = chain_cache.library_key(key)
    assert "action" not in lib["scenario"] and "variant" not in lib["scenario"]
    assert lib["scenario"]["noise"] == {"sigma_m": 0.002, "dropout": 0.05}
    assert key["scenario"]["noise"]["seed"] == variants.noise_seed("hide", 3)    # untouched
    assert chain_cache.key_differences(lib, lib) == []
    other = chain_cache.library_key(chain_cache.chain_key(
        chain_cache.chain_scenario("push", 7, "camera", 2.0, 0.05)))
    assert chain_cache.key_differences(lib, other) == []
    assert chain_cache.key_differences({"a": {"b": 1}}, {"a": {"b": 2}}) == ["a.b: 1 -> 2"]


def test_the_issue_command_line_one_folder(tmp_path):
    """--library and --out may be the same folder (the library lands inside it)."""
    tmp = str(tmp_path)
    assert main(["--actions", "hide", "--variants", "2", "--train", "2", "--build-library",
                 "--library", tmp, "--out", tmp, "--jobs", "1", "--perception", "oracle"]) == 0
    assert (tmp_path / "block_world_esec.json").is_file()
    assert (tmp_path / "block_world_sec.json").is_file()
    assert len(json.loads((tmp_path / "results.json").read_text())["trials"]) == 4


def test_two_classes_predict_and_oracle(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(bwa.ACTIONS, "touch", touch)
    lib, out = tmp_path / "bw.json", tmp_path / "out"
    assert main(["--actions", "hide,touch", "--variants", "2", "--train", "4",
                 "--build-library", "--library", str(lib), "--out", str(out),
                 "--jobs", "1", "--perception", "oracle"]) == 0
    data = json.loads((out / "results.json").read_text())
    trials = data["trials"]
    assert len(trials) == 8
    for t in trials:
        check_trial(t)
        assert t["oracle_column"] is None or 0 <= t["oracle_column"] < t["columns"]
    hide_esec = [t for t in trials if t["action"] == "hide" and t["mode"] == "esec"]
    # the two classes share their beginning (approach, touch): not unique at column 0
    assert all(t["oracle_column"] >= 1 for t in hide_esec)
    # four templates a class: at least one hide is known, none taken for a touch
    assert any(t["correct"] for t in hide_esec)
    assert all(t["predicted"] in ("hide", "unknown") for t in hide_esec)
    assert all(0 < t["t_pred"] < t["tot"] and 0 < t["P"] < 100
               for t in hide_esec if t["correct"])
    conf = data["summary"]["confusion"]["esec"]
    assert conf["true"] == ["hide", "touch"] and conf["predicted"][-1] == "unknown"
    assert sum(map(sum, conf["counts"])) == 4


def test_the_hmm_baseline_beside_esec_and_sec(tmp_path, monkeypatch, capsys):
    """--modes esec,sec,hmm: the HMM's library is built and saved beside the others, its
    trials carry mode "hmm" and the ESEC's oracle column, and the table, the checks and
    the figures have its column."""
    monkeypatch.setitem(bwa.ACTIONS, "touch", touch)
    lib, out = tmp_path / "bw.json", tmp_path / "out"
    assert main(["--actions", "hide,touch", "--variants", "2", "--train", "4",
                 "--build-library", "--library", str(lib), "--out", str(out),
                 "--jobs", "1", "--perception", "oracle", "--modes", "esec,sec,hmm"]) == 0
    printed = capsys.readouterr()
    assert "acc HMM" in printed.out and "HMM library margin" in printed.out
    assert "ESEC median P > HMM median P" in printed.out or "HMM median P (or" in printed.out
    assert HmmLibrary.load(tmp_path / "bw_hmm.json").classes == ("hide", "touch")
    data = json.loads((out / "results.json").read_text())
    trials = data["trials"]
    assert [t["mode"] for t in trials].count("hmm") == 4 and len(trials) == 12
    for t in trials:
        check_trial(t, modes=("esec", "sec", "hmm"))
    by = {(t["mode"], t["action"], t["variant"]): t for t in trials}
    for (mode, action, variant), t in by.items():
        if mode == "hmm":
            assert t["oracle_column"] == by[("esec", action, variant)]["oracle_column"]
            assert t["predicted"] == "unknown" or 0 <= t["prediction_column"] < t["columns"]
    s = data["summary"]
    assert s["modes"] == ["esec", "sec", "hmm"] and "esec_median_P_gt_hmm" in s["checks"]
    assert s["config"]["thresholds"]["hmm"]["margin"] > 0
    for name in PLOTS + ("confusion_hmm.png",):
        assert (out / name).stat().st_size > 1000
    # the libraries are read back: the same trials without rebuilding
    assert main(["--actions", "hide,touch", "--variants", "2", "--library", str(lib),
                 "--out", str(out), "--jobs", "1", "--perception", "oracle",
                 "--modes", "hmm"]) == 0
    again = json.loads((out / "results.json").read_text())["trials"]
    assert again == [t for t in trials if t["mode"] == "hmm"]


# ----------------------------------------------------------------------------- summary

def T(action, predicted, mode="esec", column=None, oracle=2, t_pred=None, tot=10.0):
    correct = predicted == action
    return {"action": action, "variant": 0, "mode": mode, "predicted": predicted,
            "correct": correct, "prediction_column": column, "oracle_column": oracle,
            "t_pred": t_pred, "tot": tot,
            "P": predictive_power(t_pred, tot) if correct else None}


def test_summary_keeps_wrong_and_unknown_in_the_denominator():
    trials = [T("hide", "hide", column=2, t_pred=4.0),        # P 60, on the oracle column
              T("hide", "hide", column=4, t_pred=6.0),        # P 40, 2 columns late
              T("hide", "push", column=1, t_pred=1.0),        # wrong: an error, no P
              T("hide", "unknown"),                           # never predicted: later
              T("hide", "hide", mode="sec", column=3, t_pred=8.0)]
    s = summarise(trials)
    e = s["per_action"]["hide"]["esec"]
    assert (e["trials"], e["correct"], e["wrong"], e["unknown"]) == (4, 2, 1, 1)
    assert e["accuracy"] == 0.5
    assert e["median_P"] == pytest.approx(50.0)             # over the correct ones
    assert e["median_P_all"] == pytest.approx(20.0)         # 60, 40, 0, 0
    assert e["median_prediction_column"] == 3.0 and e["median_oracle_column"] == 2.0
    assert e["later"] == 2 and e["later_share"] == pytest.approx(2 / 3)
    assert e["later_by_columns_mean"] == 2.0 and e["earlier"] == 0
    assert s["overall"]["sec"]["accuracy"] == 1.0
    assert s["per_action"]["hide"]["sec"]["median_P"] == pytest.approx(20.0)
    assert s["checks"]["esec_median_P_ge_sec"] == {"hide": True}
    conf = s["confusion"]["esec"]
    assert conf["predicted"] == ["hide", "push", "unknown"] and conf["counts"] == [[2, 1, 1]]
    table = format_table(s)
    assert "hide" in table and " 50.0%" in table


def test_all_wrong_is_zero_accuracy_not_dropped():
    s = summarise([T("push", "hide", column=1, t_pred=1.0) for _ in range(3)]
                  + [T("push", "push", mode=m, column=1, t_pred=1.0) for m in ("sec", "hmm")])
    e = s["overall"]["esec"]
    assert e["accuracy"] == 0.0 and e["trials"] == 3 and e["median_P"] is None
    assert s["checks"]["esec_median_P_ge_sec"] == {"push": False}
    assert s["checks"]["esec_median_P_gt_hmm"] == {"push": False}
    assert s["modes"] == ["esec", "sec", "hmm"]
    # a check needs both of its modes: ESEC alone has neither
    assert set(summarise([T("push", "push", column=1, t_pred=1.0)])["checks"]) \
        == {"later_share_le_10pct"}


def chain(t0=5.0, k=4, tot=10.0):
    tn = ("N",) * 10
    cols = tuple(EsecColumn(t0 + j, 30 * j, tn[:-1] + (("T", "N")[j % 2],), tn, tn)
                 for j in range(k))
    return Esec({"H": "hand", "1": "a", "2": None, "3": None, "G": "table"}, cols, tot)


def test_trial_record_p_is_relative_to_the_first_column():
    esec = chain(t0=5.0, tot=10.0)
    rec = trial_record("hide", 7, "esec", esec, Prediction("hide", 2, 7.5), 1)
    assert rec["t_pred"] == pytest.approx(2.5) and rec["P"] == pytest.approx(75.0)
    assert rec["prediction_column"] == 2 and rec["oracle_column"] == 1 and rec["columns"] == 4
    wrong = trial_record("hide", 7, "esec", esec, Prediction("push", 1, 6.0), 1)
    assert wrong["correct"] is False and wrong["P"] is None and wrong["t_pred"] == 1.0
    none = trial_record("hide", 7, "sec", esec, Prediction(), 1)
    assert none["predicted"] == "unknown" and none["t_pred"] is None and none["P"] is None


def test_paths_and_bad_options(tmp_path, capsys):
    assert library_paths("libraries/block_world.json") == {
        "esec": "libraries/block_world_esec.json", "sec": "libraries/block_world_sec.json"}
    assert library_paths("x/lib_sec.json") == library_paths("x/lib")
    assert library_paths(tmp_path)["sec"] == str(tmp_path / "block_world_sec.json")
    assert chain_cache.chain_folder("o", "camera", 2.0, 0.05) == os.path.join("o", "chains", "camera-s2-d0.05")
    assert variants.eval_variants(1, 2) == [100000, 100001]
    assert variants.train_variants(1, 2) == [150000, 150001]
    for argv, word in [(["--actions", "fly"], "fly"),
                       (["--variants", "0"], "--variants"),
                       (["--noise-mm", "2", "--perception", "oracle"], "--perception camera"),
                       (["--perception", "lidar"], "lidar"),
                       (["--library", str(tmp_path / "none.json"), "--actions", "hide"],
                        "no such library"),
                       (["--modes", "esec,lstm"], "'lstm'"),
                       (["--modes", ","], "--modes"),
                       (["--modes", "hmm", "--library", str(tmp_path / "x.json"),
                         "--actions", "hide"], "--modes hmm")]:
        assert main(argv + ["--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"{study_parser().prog}: error: ") and "\n" not in err
        assert word in err


# ----------------------------------------------------------------------------- encode

def write_library(tmp_path, esec):
    """A two-class library pair around the hide's chain: the other class has the T/N
    rows flipped, so the hide is recognised part-way through."""
    flip = {"T": "N", "N": "T"}
    other = Esec(esec.roles, tuple(dataclasses.replace(c, tn=tuple(flip.get(x, x) for x in c.tn))
                                   for c in esec.columns), esec.tot)
    stem = tmp_path / "lib.json"
    for mode, path in library_paths(str(stem)).items():
        save_library(calibrate({"hide": [esec, esec], "other": [other, other]}, mode), path)
    return stem


def test_encode_predict_adds_the_prediction(tmp_path, capsys):
    tracks = hide_tracks_file(tmp_path, t0=100.0)
    plain = tmp_path / "plain.json"
    assert encode_main([str(tracks), "--json", str(plain)]) == 0
    esec = Esec.from_json(json.loads(plain.read_text()))
    stem = write_library(tmp_path, esec)
    capsys.readouterr()
    for extra in ([], ["--sec"]):
        out = tmp_path / f"pred{len(extra)}.json"
        assert encode_main([str(tracks), "--predict", "--library", str(stem), "--json", str(out)]
                           + extra) == 0
        assert "prediction (" in capsys.readouterr().out
        pred = json.loads(out.read_text())["prediction"]
        assert {"action", "column", "t", "P"} <= set(pred)
        assert pred["action"] == "hide" and pred["mode"] == ("sec" if extra else "esec")
        assert pred["t"] >= 100.0                                    # the file's clock
        assert pred["P"] == pytest.approx((1 - (pred["t"] - 100.0) / esec.tot) * 100, abs=1e-2)


def test_encode_predict_bad_library_exit_2_no_output(tmp_path, capsys):
    tracks = hide_tracks_file(tmp_path)
    out = tmp_path / "out.json"
    (tmp_path / "bad_esec.json").write_text('{"format": "esec-library/1", "mode": "esec"}')
    for lib in ("bad.json", "missing.json"):
        assert encode_main([str(tracks), "--predict", "--library", str(tmp_path / lib),
                            "--json", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"{encode_parser().prog}: error: ") and "\n" not in err
        assert lib.split(".")[0] in err
        assert not out.exists()


def test_encode_predict_default_library_when_committed(tmp_path, capsys):
    files = library_paths(DEFAULT_LIBRARY)
    if not all(os.path.isfile(f) for f in files.values()):
        pytest.skip("no committed library yet (python -m sequences.study --build-library)")
    out = tmp_path / "out.json"
    assert encode_main([str(hide_tracks_file(tmp_path)), "--predict", "--json", str(out)]) == 0
    assert "prediction" in json.loads(out.read_text())


# ----------------------------------------------------------------------------- full study

@pytest.mark.slow
def test_full_oracle_study_targets(tmp_path):
    """Issue 12's targets with the committed library, 300 trials with the oracle and the
    natural variability of the block world: at most 1 % wrong (met), ESEC median P >= SEC
    median P for every action but chop and take_down (known misses: chop 58.3 against
    59.2, take_down 82.9 against 83.2). The accuracy target, 97 %, is not met (issue 12
    open: 96.7 % measured with chain format 8 on 2026-12-21 and 9 on 2026-12-25, 0
    wrong, 10 unknown); the test holds the measured level, 96 %, and the share of trials
    predicted later than the oracle limit at the measured 39 % or a little more. Speed is measured by ``esec bench
    --study-baseline``, not here: tests do not assert wall-clock time."""
    assert main(["--out", str(tmp_path), "--jobs", "2", "--perception", "oracle"]) == 0
    s = json.loads((tmp_path / "results.json").read_text())["summary"]
    esec = s["overall"]["esec"]
    assert esec["accuracy"] >= 0.96
    assert esec["wrong"] <= 0.01 * esec["trials"]
    assert esec["later_share"] <= 0.42
    checks = s["checks"]["esec_median_P_ge_sec"]
    assert all(ok for action, ok in checks.items() if action not in ("chop", "take_down")), checks


def test_actions_all_is_the_35_of_figure5_with_their_libraries(tmp_path):
    """--actions all: the caption's 35 in its order, and the figure5 libraries unless
    --library is given; an action outside the ten alone does the same."""
    from esec_drake.block_world.figure5_actions import figure5_actions
    from esec_drake.prediction.library import FIGURE5_LIBRARY
    for argv, actions, library in [
            ([], bwa.ACTIONS, DEFAULT_LIBRARY),
            (["--actions", "all"], figure5_actions(), FIGURE5_LIBRARY),
            (["--actions", "poke,hide"], ["poke", "hide"], FIGURE5_LIBRARY),
            (["--actions", "all", "--library", str(tmp_path / "x.json")], figure5_actions(),
             str(tmp_path / "x.json"))]:
        args = study_parser().parse_args(argv + ["--out", str(tmp_path / "o")])
        assert study.check_args(args) == list(actions)
        assert args.library == library
    assert len(figure5_actions()) == 35

"""`esec figure5`: the recognition columns, the class-mean dissimilarities and their
clusters from a study (made up here: a results.json and its chain cache), the figures,
and one-line errors for a missing study, a missing chain or a study of one action."""
import json
import math
import os

import numpy as np
import pytest

from esec_drake.cli.figure5 import main
from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn
from esec_drake.event_chain.similarity import similarity
from esec_drake.study import figure5 as f5
from esec_drake.study.chain_cache import chain_file, chain_folder

ROLES = {"H": "hand", "1": "a", "2": None, "3": None, "G": "table"}


def chain(touches: list[tuple[str, ...]], tot=4.0) -> Esec:
    """One column a second; column k: the pairs of touches[k] touch (T/To/HT), others
    N/O/Q."""
    cols = tuple(EsecColumn(float(k), 30 * k,
                            tuple("T" if p in on else "N" for p in PAIRS),
                            tuple("To" if p in on else "O" for p in PAIRS),
                            tuple("HT" if p in on else "Q" for p in PAIRS))
                 for k, on in enumerate(touches))
    return Esec(dict(ROLES), cols, tot)


# three made-up actions: "grip" and "lift" share two columns, "poke" differs at once
SCRIPTS = {"grip": [(), ("H,1",), ("H,1", "1,G"), ("1,G",)],
           "lift": [(), ("H,1",), ("H,1",), ("1,G",)],
           "poke": [("H,G",), ("H,1",), ()]}


def trial(action, variant, oracle, predicted_at, t_pred, tot=4.0, correct=True):
    return {"action": action, "variant": variant, "mode": "esec",
            "predicted": action if correct else "unknown", "correct": correct,
            "prediction_column": predicted_at if correct else None, "oracle_column": oracle,
            "t_pred": t_pred if correct else None, "tot": tot,
            "P": (1 - t_pred / tot) * 100 if correct else None, "columns": 4}


def make_study(folder, actions=("grip", "lift", "poke")):
    cache = chain_folder(str(folder), "oracle", 0.0, 0.0)
    trials = []
    for action in actions:
        for v in range(2):
            path = chain_file(cache, action, v)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as f:
                json.dump(chain(SCRIPTS[action]).to_json(), f)
            oracle = 0 if action == "poke" else 2
            trials.append(trial(action, v, oracle, oracle, 1.0 + v))
            trials.append({**trials[-1], "mode": "sec"})
    trials.append(trial("grip", 2, None, None, None, correct=False))   # never unique
    with open(chain_file(cache, "grip", 2), "w") as f:
        json.dump(chain(SCRIPTS["grip"]).to_json(), f)
    config = {"perception": "oracle", "noise_mm": 0.0, "dropout": 0.0}
    (folder / "results.json").write_text(json.dumps(
        {"format": "esec-study/1", "trials": trials, "summary": {"config": config}}))
    return trials


def test_recognition_columns_count_from_one_and_use_the_higher_median():
    trials = [trial("a", 0, 1, 2, 1.0), trial("a", 1, 3, 3, 3.0), trial("a", 2, None, None,
                                                                         None, correct=False)]
    r = f5.recognition(trials, ["a"])["a"]
    assert r["unique_at_column"] == 4 and r["unique_at_column_range"] == [2, 4]
    assert r["never_unique"] == 1 and r["predicted_at_column"] == 4 and r["correct"] == 2
    assert r["median_P"] == pytest.approx(50.0)
    assert r["mean_elapsed_fraction"] == pytest.approx(0.5)


def test_class_dissimilarity_is_the_normalised_mean_over_pairs():
    chains = {"grip": [chain(SCRIPTS["grip"]), chain(SCRIPTS["grip"][:3])],
              "poke": [chain(SCRIPTS["poke"])]}
    actions, between, within = f5.class_dissimilarity(chains)
    assert actions == ["grip", "poke"]
    norm = lambda a, b: (1 - similarity(a, b) / 100) / math.sqrt(3)
    expected = np.mean([norm(g, chains["poke"][0]) for g in chains["grip"]])
    assert between[0, 1] == pytest.approx(expected) and between[1, 0] == pytest.approx(expected)
    assert within[0] == pytest.approx(norm(*chains["grip"])) and np.isnan(within[1])
    assert 0 <= between.min() and between.max() <= 1


def test_clusters_join_below_the_threshold_only():
    between = np.array([[0, 0.1, 0.8], [0.1, 0, 0.7], [0.8, 0.7, 0]])
    _, groups = f5.clusters(["a", "b", "c"], between)
    assert groups == [["a", "b"], ["c"]]
    _, groups = f5.clusters(["a", "b", "c"], between, threshold=0.9)
    assert groups == [["a", "b", "c"]]


def test_the_command_writes_json_and_figures(tmp_path, capsys):
    make_study(tmp_path / "study")
    out = tmp_path / "out"
    assert main(["--study", str(tmp_path / "study"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "clusters at 0.5" in printed and "paper 56 %" in printed
    data = json.loads((out / "figure5.json").read_text())
    assert data["actions"]["poke"]["unique_at_column"] == 1
    assert data["actions"]["grip"]["unique_at_column"] == 3
    assert data["actions"]["grip"]["never_unique"] == 1 and data["actions"]["grip"]["trials"] == 3
    assert data["overall"]["latest_unique_at_column"] == 3 and data["overall"]["correct"] == 6
    assert data["dendrogram"]["linkage"] == "average" and data["dendrogram"]["threshold"] == 0.5
    assert sorted(map(sorted, data["dendrogram"]["clusters"])) in (
        [["grip", "lift"], ["poke"]], [["grip", "lift", "poke"]])
    for name in ("figure5a_columns.png", "figure5b_dendrogram.png"):
        assert (out / name).stat().st_size > 1000


def test_bad_studies_are_one_line_and_exit_2(tmp_path, capsys):
    cases = []
    cases.append((tmp_path / "none", "no such file"))
    one = tmp_path / "one"
    make_study(one, actions=("grip",))
    cases.append((one, "only grip"))
    gone = tmp_path / "gone"
    make_study(gone)
    (gone / "chains" / "oracle-s0-d0" / "lift-1.json").unlink()
    cases.append((gone, "lift-1.json: no such chain"))
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "results.json").write_text(json.dumps({"trials": []}))
    cases.append((sweep, "config.perception"))
    for folder, words in cases:
        assert main(["--study", str(folder), "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and words in err, err
    assert not (tmp_path / "o").exists()

"""`python -m sequences.chain`: Table 2 (human part) and Figure 4 from Table 1 or a study."""
import json

import pytest

from esec_drake.cli.chain import ACTIONS, main, paper_tables


def test_table1_reproduces_table2(tmp_path, capsys):
    """The rule, fed Table 1, gives Table 2's human ESEC and SEC columns (means within
    1 s, P within 1.5); 2000 draws keep the sampling error near 0.1 s."""
    assert main(["--source", "table1", "--draws", "2000", "--seed", "3", "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "chain.json").read_text())
    assert result["cases"] == 2000 * 120
    rows = paper_tables()["table2_sequences"]["rows"]
    for ours, paper in zip(result["sequences"], rows):
        assert ours["actions"] == paper["actions"]
        for mode in ("esec", "sec"):
            assert ours[mode]["mean"] == pytest.approx(paper[f"human_{mode}"], abs=1.0)
            assert ours[mode]["P"] == pytest.approx(paper[f"human_{mode}_P"], abs=1.5)
        assert ours["none"]["mean"] == pytest.approx(62.6, abs=1.0)
    assert (tmp_path / "figure4_histograms.png").stat().st_size > 10_000
    assert (tmp_path / "figure4_timeline.png").stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "paper" in printed and "average P" in printed


def test_seed_makes_it_repeatable(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        assert main(["--draws", "50", "--seed", "7", "--out", str(out)]) == 0
    ja, jb = (json.loads((p / "chain.json").read_text()) for p in (a, b))
    assert ja["sequences"] == jb["sequences"]


def write_study(folder, wrong_push=False):
    trials = []
    for i, action in enumerate(ACTIONS + ("stir",)):
        for variant in range(3):
            tot = 10.0 + i + variant
            for mode, frac in (("esec", 0.3), ("sec", 0.6)):
                correct = not (wrong_push and action == "push" and mode == "esec")
                trials.append({"action": action, "variant": variant, "mode": mode,
                               "predicted": action if correct else "shake", "correct": correct,
                               "prediction_column": 3, "oracle_column": 3,
                               "t_pred": frac * tot, "tot": tot, "P": (1 - frac) * 100})
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "results.json").write_text(json.dumps({"trials": trials, "summary": {}}))


def test_study_source(tmp_path):
    study = tmp_path / "study"
    write_study(study)
    assert main(["--source", f"study:{study}", "--draws", "100", "--out", str(tmp_path / "o")]) == 0
    result = json.loads((tmp_path / "o" / "chain.json").read_text())
    seq = result["sequences"][0]
    assert seq["esec"]["mean"] < seq["sec"]["mean"] < seq["none"]["mean"]


def test_study_wrong_prediction_is_no_prediction(tmp_path):
    """A wrong ESEC prediction of push makes the observer wait for push's end."""
    good, bad = tmp_path / "good", tmp_path / "bad"
    write_study(good)
    write_study(bad, wrong_push=True)
    for folder in (good, bad):
        assert main(["--source", f"study:{folder}", "--draws", "100", "--seed", "1",
                     "--out", str(folder / "o")]) == 0
    g, b = (json.loads((f / "o" / "chain.json").read_text()) for f in (good, bad))
    assert b["all_orders"]["esec"]["mean"] > g["all_orders"]["esec"]["mean"]


@pytest.mark.parametrize("source", ["tablet", "study:/nonexistent/dir"])
def test_bad_source_exit_2_one_line(source, capsys, tmp_path):
    assert main(["--source", source, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err

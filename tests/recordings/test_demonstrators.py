"""The second held-out set (tests/recordings/demonstrators, four demonstrators written
independently of this code): its generator's recordings load and pass its own physical
checks, one take of each action (each demonstrator in turn). Recognition is measured by
tests/recordings/evaluate.py, not asserted here."""
import importlib.util
import json
import os
import sys

import pytest

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "demonstrators")


def module(name, folder=HERE):
    if HERE not in sys.path:
        sys.path.insert(0, HERE)   # check.py imports generate by name
    spec = importlib.util.spec_from_file_location(f"recordings_{name}", os.path.join(folder, f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


generate, check = module("generate"), module("check")
TAKES = [(a, generate.DEMONSTRATORS[i % len(generate.DEMONSTRATORS)], 1 + i % 2)
         for i, a in enumerate(generate.ACTIONS)]


@pytest.mark.parametrize("action,demonstrator,take", TAKES)
def test_a_recording_loads_and_is_physically_sound(tmp_path, action, demonstrator, take):
    built = generate.build(action, demonstrator, take)
    path = tmp_path / f"{action}_{demonstrator}_{take}.json"
    path.write_text(json.dumps(built.to_json()))
    errors, info = check.check_one(str(path), built)
    assert not errors, errors
    assert info["tot"] > 2.0


def test_evaluate_reports_by_demonstrator_and_not_by_unknown_pause(tmp_path, capsys):
    """evaluate.py on this set: the action from the file name, the demonstrator from its
    ``meta`` note, and no pause or speed table (the set does not vary them one by one)."""
    evaluate = module("evaluate", os.path.dirname(HERE))
    for demonstrator in ("anna", "ben"):
        built = generate.build("push", demonstrator, 1)
        (tmp_path / f"push_{demonstrator}_1.json").write_text(json.dumps(built.to_json()))
    out = tmp_path / "summary.json"
    assert evaluate.main([str(tmp_path), "--json", str(out)]) == 0
    summary = json.loads(out.read_text())["summary"]
    esec = summary["esec"]
    assert summary["recordings"] == 2 and sum(esec["total"].values()) == 2
    assert set(esec["per_demonstrator"]) == {"anna", "ben"} and list(esec["per_pause"]) == ["None"]
    text = capsys.readouterr().out
    assert "by demonstrator" in text and "by pause" not in text


def test_evaluate_takes_another_library_and_refuses_a_missing_one(tmp_path, capsys):
    """``--library PATH``: the libraries at PATH (a copy of the default ones here: the same
    outcome); a PATH with no library is one line and exit 2, before any encoding."""
    import shutil

    from esec_drake.prediction.library import DEFAULT_LIBRARY, library_paths
    evaluate = module("evaluate", os.path.dirname(HERE))
    recordings = tmp_path / "recordings"
    recordings.mkdir()
    built = generate.build("push", "ben", 1)
    (recordings / "push_ben_1.json").write_text(json.dumps(built.to_json()))
    stem = tmp_path / "copy" / "library.json"
    stem.parent.mkdir()
    for mode, file in library_paths(str(stem)).items():
        shutil.copy(library_paths(DEFAULT_LIBRARY)[mode], file)
    summaries = []
    for extra in ([], ["--library", str(stem)]):
        out = tmp_path / f"summary{len(summaries)}.json"
        assert evaluate.main([str(recordings), "--json", str(out), *extra]) == 0
        summaries.append(json.loads(out.read_text())["results"])
    assert summaries[0] == summaries[1]
    capsys.readouterr()
    assert evaluate.main([str(recordings), "--library", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "no such library file" in err[0]

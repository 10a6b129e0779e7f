"""The committed libraries are what ``esec study --build-library`` makes now: the training
variants simulated with the oracle give the same templates, and calibration the same
thresholds, as ``libraries/block_world_{esec,sec}.json``; the HMM baseline's models in
``libraries/block_world_hmm.json`` are those its training fits on the same chains.

Two forms, both behind the ``slow`` marker:

- reduced (always, so in CI's ``make test``; about a minute: 100 training chains of each): the training chains of two
  classes are simulated and must equal those classes' committed templates, cell for cell;
  both modes are then calibrated on them plus the committed templates of the other
  classes (every training chain is a template) and must give the
  committed thresholds and calibration outcome; the HMMs of the same two classes are
  fitted again on the training chains (the ESEC library's templates, put back in
  training order) and must equal the committed models;
- full (opt-in, 1.5 to 2 minutes with 2 jobs): ``ESEC_FULL_LIBRARY=1 .venv/bin/python -m
  pytest -m slow tests/study/test_library_rebuild.py`` rebuilds the three libraries from
  all classes with the study's own command in a temporary folder and compares every
  template, threshold, model and margin with the committed files (the HMM's calibration
  adds 2 minutes).

When they fail after a deliberate change of chains (``CHAIN_FORMAT_VERSION`` bumped),
rebuild the committed libraries with ``esec study --build-library``.
"""
import json
import os

import numpy as np
import pytest

from esec_drake.cli.study import ALIGNMENT, ERROR_COST, NEIGHBOURS, RATIO, main
from esec_drake.prediction import hmm_core
from esec_drake.prediction.library import (
    ALL_MODES,
    DEFAULT_LIBRARY,
    library_paths,
    load_library,
)
from esec_drake.prediction.predictor_core import MODES, calibrate
from esec_drake.study.chain_cache import ChainSource
from esec_drake.study.variants import train_variants

REDUCED_CLASSES = ("take_down", "push")   # two of the shorter actions
FULL = os.environ.get("ESEC_FULL_LIBRARY", "") not in ("", "0")


def committed():
    return {mode: load_library(DEFAULT_LIBRARY, mode) for mode in MODES}


def chain_docs(chains):
    return [e.to_json() for e in chains]


def training_order(library) -> dict:
    """The training chains of every class in the order they were simulated: a library
    of every training chain holds them drawn without replacement (``templates_chosen``)."""
    out = {}
    for name in library.classes:
        chosen = library.meta["templates_chosen"][name]
        order = sorted(range(len(chosen)), key=lambda j: chosen[j])
        out[name] = [library.templates[name][j] for j in order]
    return out


def check_hmm_models(built, committed_hmm, classes):
    """The models of ``classes`` equal, feature for feature (the file keeps 5 decimals)."""
    keys = lambda lib: {f: k for k, f in enumerate(lib.features)}
    mine, theirs = keys(built), keys(committed_hmm)
    assert set(mine) == set(theirs)
    columns = [theirs[f] for f in built.features]
    for name in classes:
        a, b = built.models[name], committed_hmm.models[name]
        assert np.allclose(np.exp(a.start), np.exp(b.start), atol=2e-5), name
        assert np.allclose(np.exp(a.transitions), np.exp(b.transitions), atol=2e-5), name
        assert np.allclose(a.emissions, b.emissions[:, columns], atol=1e-4), name


def check_thresholds(built, lib, mode):
    assert (built.high, built.low, built.gap) == (lib.high, lib.low, lib.gap), mode
    assert built.meta["calibration"] == lib.meta["calibration"], mode


@pytest.mark.slow
def test_reduced_rebuild_gives_the_committed_templates_and_thresholds(tmp_path):
    libs = committed()
    meta = libs["esec"].meta
    assert meta["train_per_class"] == meta["templates_per_class"]  # every one a template
    assert libs["esec"].neighbours == NEIGHBOURS
    assert (libs["esec"].alignment, libs["esec"].ratio) == (ALIGNMENT, RATIO)
    variants = train_variants(meta["seed"], meta["train_per_class"])
    assert [variants[0], variants[-1]] == meta["train_variants"]
    with ChainSource(str(tmp_path), 2) as source:
        rebuilt = source.chains(list(REDUCED_CLASSES), variants, "oracle", label="training")
        assert meta["chain_key"] == source.library_key()
    for name in REDUCED_CLASSES:
        assert chain_docs(rebuilt[name]) == chain_docs(libs["esec"].templates[name]), name
    for mode in MODES:
        lib = libs[mode]
        training = {name: list(rebuilt[name]) if name in rebuilt else list(lib.templates[name])
                    for name in lib.classes}
        built = calibrate(training, mode, meta["train_per_class"], meta["seed"], {},
                          neighbours=NEIGHBOURS, error_cost=ERROR_COST,
                          alignment=ALIGNMENT, ratio=RATIO)
        assert built.meta["templates_chosen"] == lib.meta["templates_chosen"], mode
        check_thresholds(built, lib, mode)
    # the HMMs: the same chains, fitted again (two classes; the margin needs them all,
    # which the full form checks)
    hmm = load_library(DEFAULT_LIBRARY, "hmm")
    assert hmm.meta["chain_key"] == meta["chain_key"]
    assert hmm.meta["training"] == {name: meta["train_per_class"] for name in hmm.classes}
    training = training_order(libs["esec"])
    for name in REDUCED_CLASSES:
        assert chain_docs(training[name]) == chain_docs(rebuilt[name]), name
    features = tuple(hmm_core._features([e for name in hmm.classes for e in training[name]]))
    built = hmm_core.HmmLibrary(hmm.classes, features, {
        name: hmm_core.fit_class(training[name], features, hmm.meta["states"][name],
                                 hmm.meta["seed"]) if name in REDUCED_CLASSES
        else hmm.models[name] for name in hmm.classes}, hmm.margin)
    assert built.features == hmm.features
    check_hmm_models(built, hmm, REDUCED_CLASSES)


@pytest.mark.slow
@pytest.mark.skipif(not FULL, reason="the full library rebuild is opt-in: ESEC_FULL_LIBRARY=1")
def test_full_rebuild_gives_the_committed_libraries(tmp_path):
    stem = tmp_path / "lib" / "block_world.json"
    assert main(["--build-library", "--perception", "oracle", "--variants", "1",
                 "--out", str(tmp_path / "out"), "--library", str(stem), "--jobs", "2",
                 "--modes", ",".join(ALL_MODES)]) == 0
    hmm, built_hmm = load_library(DEFAULT_LIBRARY, "hmm"), load_library(str(stem), "hmm")
    check_hmm_models(built_hmm, hmm, hmm.classes)
    assert built_hmm.margin == pytest.approx(hmm.margin, rel=1e-9)
    assert built_hmm.meta == hmm.meta
    for mode, lib in committed().items():
        built = load_library(str(stem), mode)
        assert built.classes == lib.classes, mode
        for name in lib.classes:
            assert chain_docs(built.templates[name]) == chain_docs(lib.templates[name]), (mode, name)
        check_thresholds(built, lib, mode)
        file = json.loads(open(library_paths(str(stem))[mode]).read())
        assert file["meta"] == json.loads(open(library_paths(DEFAULT_LIBRARY)[mode]).read())["meta"]


def test_the_figure5_libraries_are_of_the_35_actions_and_the_same_inputs():
    """libraries/figure5_{esec,sec,hmm}.json (esec study --actions all --build-library
    --modes esec,sec,hmm): every action of the caption, in its order, from training chains
    made from the inputs the ten's were (the same scenario, relations and Drake)."""
    from esec_drake.block_world.figure5_actions import figure5_actions
    from esec_drake.prediction.library import FIGURE5_LIBRARY
    ten = committed()["esec"].meta["chain_key"]
    for mode in ALL_MODES:
        lib = load_library(FIGURE5_LIBRARY, mode)
        assert list(lib.classes) == figure5_actions(), mode
        assert lib.meta["chain_key"] == ten, mode
        assert lib.meta["train_per_class"] == 100, mode

"""The HMM baseline (esec_drake.prediction.hmm_core): per-frame states from a chain, the
forward log-likelihood against hmmlearn's own, training and the calibrated online
decision on two made-up classes, and the library file."""
import json

import numpy as np
import pytest

from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn
from esec_drake.prediction import hmm_core
from esec_drake.prediction.hmm_core import HmmLibrary, frame_states

ROLES = {"H": "hand", "1": "a", "2": "b", "3": None, "G": "table"}


def column(t, touching=(), moving=()):
    """A column at ``t``: the pairs in ``touching`` read T (To, and MT where in
    ``moving``), every other pair N/O/Q."""
    tn = tuple("T" if p in touching else "N" for p in PAIRS)
    ssr = tuple("To" if p in touching else "O" for p in PAIRS)
    dsr = tuple(("MT" if p in moving else "HT") if p in touching else "Q" for p in PAIRS)
    return EsecColumn(float(t), int(round(30 * t)), tn, ssr, dsr)


def make(kind: str, rng) -> Esec:
    """Two classes that share their beginning (the hand touches a, resting on the table)
    and then differ: "lift" takes a off the table, "slide" keeps it there and moves it.
    Every phase lasts 0.5-1.5 s, so no two chains are timed alike."""
    d = rng.uniform(0.5, 1.5, 5)
    t = np.concatenate([[0.0], np.cumsum(d)])
    cols = [column(t[0], touching=("1,G",)),
            column(t[1], touching=("H,1", "1,G"))]
    if kind == "lift":
        cols += [column(t[2], touching=("H,1",), moving=("H,1",)),
                 column(t[3], touching=("H,1", "1,G")),
                 column(t[4], touching=("1,G",))]
    else:
        cols += [column(t[2], touching=("H,1", "1,G"), moving=("H,1", "1,G")),
                 column(t[3], touching=("H,1", "1,G")),
                 column(t[4], touching=("1,G",))]
    return Esec(dict(ROLES), tuple(cols), float(t[5]))


@pytest.fixture(scope="module")
def trained():
    rng = np.random.default_rng(3)
    training = {k: [make(k, rng) for _ in range(12)] for k in ("lift", "slide")}
    return training, hmm_core.train(training, seed=0, meta={"note": "test"})


def test_frame_states_hold_each_column_from_its_onset():
    e = Esec(dict(ROLES), (column(0.0), column(0.35, ("H,1",)), column(1.0)), 1.5)
    times, col = frame_states(e)
    assert np.allclose(times, np.arange(16) / 10)
    assert col.tolist() == [0] * 4 + [1] * 6 + [2] * 6
    # a chain still growing (tot unknown) ends at its last column
    times, col = frame_states(Esec(dict(ROLES), e.columns, None))
    assert times[-1] == pytest.approx(1.0) and col[-1] == 2
    with pytest.raises(ValueError, match="at least one column"):
        frame_states(Esec(dict(ROLES), (), 1.0))


def test_forward_is_hmmlearns_likelihood_of_every_prefix(trained):
    """The library's scaled forward pass gives, at every frame, the log-likelihood
    hmmlearn computes for that prefix with the same parameters."""
    training, library = trained
    e = training["lift"][0]
    times, _, loglik = library.curves(e)
    model = library.models["lift"]
    hmm = hmm_core._cell_hmm()(n_components=len(model.start), n_trials=hmm_core.CELLS,
                                implementation="log")
    hmm.startprob_ = np.exp(model.start)
    hmm.transmat_ = np.exp(model.transitions)
    hmm.emissionprob_ = np.exp(model.emissions) / hmm_core.CELLS
    hmm.n_features = len(library.features)
    feats = hmm_core._observed(e, hmm_core._feature_index(library.features))[2]
    x = np.zeros((len(feats), len(library.features)), dtype=np.int64)
    np.put_along_axis(x, feats, 1, axis=1)
    # hmmlearn's emission per row carries 30 log(1/30) more (the probabilities are
    # stored per cell, hmmlearn's per feature over all cells)
    shift = hmm_core.CELLS * np.log(hmm_core.CELLS)
    for k in (1, 5, len(x) // 2, len(x)):
        assert hmm.score(x[:k]) + k * shift == pytest.approx(loglik[0, k - 1], rel=1e-9)
    assert len(times) == loglik.shape[1]


def test_two_classes_are_told_apart_before_the_end(trained):
    training, library = trained
    assert library.classes == ("lift", "slide") and library.margin > 0
    cal = library.meta["calibration"]
    assert cal["held_out_chains"] == 24 and cal["errors"] == 0
    assert library.meta["note"] == "test" and library.meta["states"] == {"lift": 5, "slide": 5}
    rng = np.random.default_rng(11)
    for kind in ("lift", "slide"):
        for _ in range(5):
            e = make(kind, rng)
            p = library.predict(e)
            assert p.action == kind and p.mode == "hmm"
            # decided after the shared beginning (column 2 on), before the hand lets go
            assert 2 <= p.column <= 3 and p.t < e.columns[4].t


def test_a_value_never_seen_in_training_lowers_but_does_not_rule_out(trained):
    _, library = trained
    e = make("lift", np.random.default_rng(5))
    odd = e.columns[2]
    strange = EsecColumn(odd.t, odd.frame, odd.tn, ("Xy",) + odd.ssr[1:], odd.dsr)
    other = Esec(e.roles, e.columns[:2] + (strange,) + e.columns[3:], e.tot)
    _, _, before = library.curves(e)
    _, _, after = library.curves(other)
    assert np.all(np.isfinite(after)) and after[0, -1] < before[0, -1]


def test_the_library_file_round_trip_and_bad_files(trained, tmp_path):
    training, library = trained
    path = tmp_path / "lib_hmm.json"
    hmm_core.save_hmm_library(library, str(path))
    back = HmmLibrary.load(path)
    assert back.classes == library.classes and back.margin == library.margin
    e = training["slide"][3]
    assert np.allclose(back.curves(e)[2], library.curves(e)[2], atol=1e-3)
    assert back.predict(e) == library.predict(e)
    data = json.loads(path.read_text())
    for change, field in [({"format": "esec-library/1"}, "format"),
                          ({"frame_rate": 30.0}, "frame_rate"),
                          ({"margin": -1}, "models"),
                          ({"models": {"lift": {"start": [0.0]}}}, "models")]:
        (tmp_path / "bad.json").write_text(json.dumps({**data, **change}))
        with pytest.raises(ValueError, match=f"bad.json: field '{field}'"):
            HmmLibrary.load(tmp_path / "bad.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ValueError, match="not JSON"):
        HmmLibrary.load(tmp_path / "bad.json")


def test_training_needs_chains_of_every_class():
    with pytest.raises(ValueError, match="every class"):
        hmm_core.train({"lift": []})

"""Early action prediction (esec_drake.prediction.predictor_core and .predictor).

Synthetic chains built by hand: three classes share columns 0-1 (the hand touches 1);
"put" diverges from the others at column 2, "push" and "hide" share column 2 and diverge
at column 3. Each class has noisy variants (one DSR cell off; one chain a column longer,
which exercises the padding of the similarity measure).
"""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from pydrake.all import AbstractValue, DiagramBuilder, LeafSystem, Simulator

from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn
from esec_drake.event_chain.similarity import (
    VOCABULARY,
    WARP_STEP,
    encode_columns,
    similarity,
    vocabulary,
)
from esec_drake.prediction import predictor_core as pc
from esec_drake.prediction.library import save_library
from esec_drake.prediction.predictor import Predictor
from esec_drake.prediction.predictor_core import Prediction, TemplateLibrary

ROW = {p: i for i, p in enumerate(PAIRS)}
ROLES = {"H": "hand", "1": "a", "2": "b", "3": "c", "G": "table"}
DEFAULT = ("N", "Ab", "S")
DT = 0.5  # seconds between columns


def column(k, cells=None, tn=None, ssr=None, dsr=None) -> EsecColumn:
    """Column k (t = k * DT): every cell N / Ab / S except ``cells`` {pair: (tn, ssr, dsr)}
    and single sub-table changes ``tn`` / ``ssr`` / ``dsr`` {pair: value}."""
    subs = [[d] * len(PAIRS) for d in DEFAULT]
    for pair, triple in (cells or {}).items():
        for s in range(3):
            subs[s][ROW[pair]] = triple[s]
    for s, changes in enumerate((tn, ssr, dsr)):
        for pair, value in (changes or {}).items():
            subs[s][ROW[pair]] = value
    return EsecColumn(k * DT, 15 * k, *(tuple(x) for x in subs))


def chain(*columns) -> Esec:
    return Esec(dict(ROLES), tuple(columns), len(columns) * DT)


GRASP = {"H,1": ("T", "To", "HT")}
SET_A = {p: ("T", "To", "MT") for p in ("1,2", "1,3", "2,3", "2,G", "H,2")}
SET_B = {p: ("T", "Be", "MA") for p in ("H,3", "H,G", "3,G", "1,G")}
SET_C = {p: ("T", "Ar", "GC") for p in ("1,2", "1,3", "2,3", "2,G", "H,2")}


def base(name: str) -> list[EsecColumn]:
    c0, c1 = column(0), column(1, GRASP)
    if name == "put":
        return [c0, c1, column(2, {**GRASP, **SET_A}), column(3, SET_A), column(4, SET_A)]
    c2 = column(2, {**GRASP, **SET_B})
    if name == "push":
        return [c0, c1, c2, column(3, {**SET_B, **SET_A}), column(4, SET_A)]
    gone = {p: ("X", "X", "X") for p in SET_B}  # hide: the SET_B objects vanish
    return [c0, c1, c2, column(3, {**gone, **SET_C}), column(4, SET_C)]


def variants(name: str) -> list[Esec]:
    """Clean; one DSR cell off in column 1; one SSR cell off in column 4; one column longer."""
    cols = base(name)
    v1 = list(cols)
    c = v1[1]
    v1[1] = EsecColumn(c.t, c.frame, c.tn, c.ssr, c.dsr[:3] + ("GC",) + c.dsr[4:])
    v2 = list(cols)
    c = v2[4]
    v2[4] = EsecColumn(c.t, c.frame, c.tn, c.ssr[:0] + ("Ar",) + c.ssr[1:], c.dsr)
    v3 = cols + [column(5)]
    return [chain(*cols), chain(*v1), chain(*v2), chain(*v3)]


CLASSES = ("put", "push", "hide")
TRAINING = {name: variants(name) for name in CLASSES}
EXPECTED = {"put": 2, "push": 3, "hide": 3}  # where the prefix becomes unique


def library(mode="esec", high=90.0, low=70.0, training=TRAINING) -> TemplateLibrary:
    templates = {name: tuple(chains) for name, chains in training.items()}
    return TemplateLibrary(mode, tuple(templates), templates, high, low, {"built": "by hand"})


def reference_means(lib: TemplateLibrary, esec: Esec, k: int) -> dict[str, float]:
    """The paper's measure (event_chain.similarity) averaged per class, by hand."""
    sec = lib.mode == "sec"
    a = esec.sec() if sec else esec
    out = {}
    for name in lib.classes:
        sims = [similarity(a, t.sec() if sec else t, sec=sec, columns=k)
                for t in lib.templates[name]]
        out[name] = sum(sims) / len(sims)
    return out


def reference_predict(lib: TemplateLibrary, esec: Esec):
    """The decision rule, by hand on reference similarities: (class, column) or None."""
    a = esec.sec() if lib.mode == "sec" else esec
    for k in range(1, len(a.columns) + 1):
        means = reference_means(lib, a, k)
        best = max(means, key=means.get)
        if means[best] >= lib.high and all(v <= lib.low for c, v in means.items() if c != best):
            return best, k - 1
    return None


# ----------------------------------------------------------------------------- similarity

def undecided(lib: TemplateLibrary) -> TemplateLibrary:
    """The library with a ``high`` no class mean reaches: every column is compared and its
    class means recorded in ``Prediction.similarities``."""
    return dataclasses.replace(lib, high=1000.0, low=0.0)


@pytest.mark.parametrize("mode", ["esec", "sec"])
def test_class_means_equal_the_paper_measure_averaged(mode):
    lib = library(mode)
    probes = [e for chains in TRAINING.values() for e in chains]
    probes.append(chain(*base("put")[:2], column(2, {**GRASP, "2,3": ("X", "X", "X")}),
                        column(3, {"3,G": ("Zz", "Yy", "Ww")})))  # strings no template has
    for esec in probes:
        n = len((esec.sec() if mode == "sec" else esec).columns)
        got = pc.predict(undecided(lib), esec).similarities
        assert len(got) == n
        for k in range(1, n + 1):
            want = reference_means(lib, esec, k)
            assert list(got[k - 1]) == list(CLASSES)
            for name in CLASSES:
                assert got[k - 1][name] == pytest.approx(want[name], abs=1e-9)


def test_padding_of_a_shorter_template_repeats_its_last_column():
    short = chain(column(0), column(1, GRASP))
    lib = TemplateLibrary("esec", ("x",), {"x": (short,)}, 1000.0, 10.0)
    long = chain(column(0), column(1, GRASP), column(2, GRASP), column(3))
    sims = [s["x"] for s in pc.predict(lib, long).similarities]
    assert sims[2] == pytest.approx(100.0)
    # column 3 differs from the repeated column 1 in one row, all three sub-rows
    assert sims[3] == pytest.approx((1 - math.sqrt(3) / 40) * 100)
    assert sims[3] == pytest.approx(similarity(long, short, columns=4), abs=1e-9)


def encoded(esec: Esec, mode: str) -> np.ndarray:
    """The chain's codes as a library encodes it (the SEC in SEC mode; the fixed
    vocabulary extended by the chain's own strings)."""
    esec = pc.mode_chain(esec, mode)
    return encode_columns(esec.columns, mode, vocabulary([esec]))


def test_encoding_is_small_integers():
    codes = encoded(TRAINING["put"][0], "esec")
    assert codes.shape == (5, 10, 3) and codes.dtype == np.int8
    assert encoded(TRAINING["put"][0], "sec").shape == (4, 10, 1)  # columns 3, 4 share T/N
    odd = chain(column(0, {"H,1": ("T", "Weird", "S")}))
    vocab = vocabulary([odd])
    assert vocab["Weird"] == len(VOCABULARY)
    assert encoded(odd, "esec")[0, ROW["H,1"], 1] == len(VOCABULARY)


# ----------------------------------------------------------------------------- prediction

@pytest.mark.parametrize("name", CLASSES)
@pytest.mark.parametrize("v", range(4))
def test_predict_gives_the_right_class_at_the_expected_column(name, v):
    lib = library()
    esec = TRAINING[name][v]
    p = pc.predict(lib, esec)
    assert (p.action, p.column) == (name, EXPECTED[name])
    assert (p.action, p.column) == reference_predict(lib, esec)
    assert p.t == esec.columns[EXPECTED[name]].t and p.mode == "esec"
    assert len(p.similarities) == EXPECTED[name] + 1  # recorded up to the decision
    for k, sims in enumerate(p.similarities, start=1):
        assert sims == pytest.approx(reference_means(lib, esec, k), abs=1e-9)


def test_a_wrong_first_decision_stands():
    # Templates for "put" only resemble the first three columns of this chain; "push" its
    # end: the early (wrong) decision is not revised by the later columns.
    lib = library()
    odd = chain(*base("put")[:3], *base("push")[3:])
    p = pc.predict(lib, odd)
    assert (p.action, p.column) == ("put", 2)


def test_identical_classes_stay_unknown():
    same = {"push": TRAINING["push"], "shove": TRAINING["push"], "put": TRAINING["put"]}
    lib = library(training=same)
    p = pc.predict(lib, TRAINING["push"][0])
    assert p.action is None and p.column is None and p.t is None
    assert len(p.similarities) == 5  # every column compared
    assert p.similarities[-1]["push"] == p.similarities[-1]["shove"]
    assert pc.predict(lib, TRAINING["put"][0]).action == "put"  # the others still work


def ssr_twins():
    """Two classes whose chains differ only in SSR cells (all ten) from column 2 on."""
    cols = base("put")
    twin = [c if k < 2 else EsecColumn(c.t, c.frame, c.tn, ("Bw",) * len(PAIRS), c.dsr)
            for k, c in enumerate(cols)]
    return {"stack": [chain(*cols)], "lean": [chain(*twin)]}


def test_sec_mode_ignores_ssr_and_dsr_differences():
    twins = ssr_twins()
    esec = library("esec", 90, 70, twins)  # Sim = 1 - 10/30 at column 2: 66.7
    sec = library("sec", 90, 70, twins)
    for name, chains in twins.items():
        p = pc.predict(esec, chains[0])
        assert (p.action, p.column) == (name, 2)
        q = pc.predict(sec, chains[0])
        assert q.action is None and q.mode == "sec"
        assert all(s["stack"] == s["lean"] == 100.0 for s in q.similarities)
        assert len(q.similarities) == 4  # the SEC has 4 columns (3 and 4 share T/N)


def retime(cols) -> Esec:
    return chain(*(EsecColumn(k * DT, 15 * k, c.tn, c.ssr, c.dsr) for k, c in enumerate(cols)))


def test_sec_columns_index_the_sec():
    # An SSR-only column inserted after the grasp: ESEC column 4 is SEC column 3.
    lib = library("sec", 95.0, 91.0)  # push/hide differ in 4 T/N cells of 40 at column 3
    for name in ("push", "hide"):
        cols = base(name)
        c1 = cols[1]
        probe = retime(cols[:2] + [EsecColumn(0, 0, c1.tn, ("Be",) + c1.ssr[1:], c1.dsr)]
                       + cols[2:])
        assert probe.sec().columns[3] == probe.columns[4]
        p = pc.predict(lib, probe)
        assert (p.action, p.column) == (name, 3) == reference_predict(lib, probe)
        assert p.t == 4 * DT and len(p.similarities) == 4


def test_advance_processes_only_new_columns_and_stops_at_the_decision():
    lib = library()
    esec = TRAINING["hide"][1]
    state = pc.initial_state(lib)
    for n in range(1, 6):
        state = pc.advance(lib, state, Esec(esec.roles, esec.columns[:n]))
        assert state.columns_seen == min(n, 4)
    assert state.prediction == pc.predict(lib, esec)
    assert pc.advance(lib, state, esec) is state


# ----------------------------------------------------------------------------- calibration

def loo_outcome(lib: TemplateLibrary, training, high, low):
    """Errors and unknowns of each training chain against the library without itself,
    by hand (a class left without templates is dropped)."""
    errors = unknown = 0
    for name, chains in training.items():
        for chain_ in chains:
            templates = {c: tuple(t for t in lib.templates[c] if t is not chain_)
                         for c in lib.classes}
            templates = {c: t for c, t in templates.items() if t}
            loo = TemplateLibrary(lib.mode, tuple(templates), templates, high, low)
            p = pc.predict(loo, chain_)
            errors += p.action is not None and p.action != name
            unknown += p.action is None
    return errors, unknown


@pytest.mark.parametrize("mode", ["esec", "sec"])
def test_calibrated_thresholds_make_no_training_error(mode):
    lib = pc.calibrate(TRAINING, mode, seed=3, meta={"variants": "hand-built"}, rule="absolute")
    cal = lib.meta["calibration"]
    assert cal["errors"] == 0 and cal["unknown"] == 0
    assert lib.meta["seed"] == 3 and lib.meta["variants"] == "hand-built"
    assert 40 <= lib.high <= 100 and 0 <= lib.low < lib.high
    assert loo_outcome(lib, TRAINING, lib.high, lib.low) == (0, 0)
    for name, chains in TRAINING.items():
        for esec in chains:
            assert pc.predict(lib, esec).action == name


def test_calibration_objective_matches_a_brute_force_over_a_small_grid():
    highs, lows = [80.0, 90.0, 99.0, 100.0], [30.0, 50.0, 70.0, 95.0]
    lib = pc.calibrate(TRAINING, "esec", highs=highs, lows=lows, rule="absolute")
    scored = []
    for h in highs:
        for low in lows:
            if low >= h:
                continue
            errors, unknown = loo_outcome(lib, TRAINING, h, low)
            pos = []
            for name, chains in TRAINING.items():
                for c in chains:
                    templates = {k: tuple(t for t in lib.templates[k] if t is not c)
                                 for k in lib.classes}
                    p = pc.predict(TemplateLibrary("esec", lib.classes, templates, h, low), c)
                    pos.append(1.0 if p.action is None else (p.column + 1) / len(c.columns))
            scored.append(((errors, unknown, round(float(np.mean(pos)), 12)), (h, low)))
    best = min(key for key, _ in scored)
    optimal = np.array([pair for key, pair in scored if key == best])
    centre = optimal.mean(axis=0)
    nearest = optimal[np.argmin(np.hypot(*(optimal - centre).T))]
    assert (lib.high, lib.low) == tuple(nearest)


def test_leave_one_out_one_chain_per_class_cannot_predict_itself():
    single = {name: [chains[0]] for name, chains in TRAINING.items()}
    lib = pc.calibrate(single, "esec", rule="absolute")
    # Against the library with itself, thresholds like 90/70 would predict every chain ...
    selfish = dataclasses.replace(lib, high=90.0, low=70.0)
    assert all(pc.predict(selfish, c[0]).action == n for n, c in single.items())
    # ... but without itself its own class has no template: no correct prediction exists,
    # so calibration must settle for thresholds that leave all unknown and make no error.
    cal = lib.meta["calibration"]
    assert cal["errors"] == 0 and cal["unknown"] == 3
    assert loo_outcome(lib, single, lib.high, lib.low) == (0, 3)
    # thresholds that self-similarity would have allowed make leave-one-out errors
    assert loo_outcome(lib, single, 90.0, 70.0)[0] > 0


def test_templates_are_a_seeded_choice():
    many = {name: chains + chains[:2] for name, chains in TRAINING.items()}  # 6 per class
    a = pc.calibrate(many, "esec", templates_per_class=3, seed=1)
    b = pc.calibrate(many, "esec", templates_per_class=3, seed=1)
    assert all(len(a.templates[n]) == 3 for n in CLASSES)
    assert a.meta["templates_chosen"] == b.meta["templates_chosen"]
    assert a.templates == b.templates and (a.high, a.low) == (b.high, b.low)
    for n in CLASSES:
        assert a.templates[n] == tuple(many[n][i] for i in a.meta["templates_chosen"][n])
    seeds = {json.dumps(pc.calibrate(many, "esec", 3, seed=s).meta["templates_chosen"])
             for s in range(6)}
    assert len(seeds) > 1


# ----------------------------------------------------------------------------- neighbours


def test_a_class_of_two_styles_is_as_near_as_its_nearest_templates():
    """A class demonstrated in two styles: with the mean over all its templates the
    observed chain (one of the styles) is only halfway similar; with neighbours = 2 it is
    as similar as its own style's templates."""
    put = base("put")
    other_style = [column(k, {**GRASP, **SET_C}) for k in range(5)]
    templates = {"put": (chain(*put), chain(*put), chain(*other_style), chain(*other_style)),
                 "push": (chain(*base("push")),)}
    mean = TemplateLibrary("esec", ("put", "push"), templates, 100.0, 0.0)
    near = TemplateLibrary("esec", ("put", "push"), templates, 100.0, 0.0, neighbours=2)
    observed = chain(*put)
    assert pc.predict(near, observed).similarities[-1]["put"] == pytest.approx(100.0)
    assert pc.predict(mean, observed).similarities[-1]["put"] < 90.0
    with pytest.raises(ValueError):
        TemplateLibrary("esec", ("put", "push"), templates, 100.0, 0.0, neighbours=-1)


def test_an_error_cost_trades_wrong_predictions_against_unknown_ones():
    """Calibrated lexicographically a library avoids every training error whatever the
    unknowns; with an error cost it may accept an error that saves more unknowns."""
    strict = pc.calibrate(TRAINING, "esec")
    costed = pc.calibrate(TRAINING, "esec", error_cost=0.5)
    s, c = strict.meta["calibration"], costed.meta["calibration"]
    assert 0.5 * c["errors"] + c["unknown"] <= 0.5 * s["errors"] + s["unknown"]
    assert c["unknown"] <= s["unknown"]


# ----------------------------------------------------------------------------- save / load

def test_save_load_round_trip(tmp_path):
    lib = pc.calibrate(TRAINING, "sec", meta={"perception": "oracle"})
    path = tmp_path / "lib.json"
    save_library(lib, str(path))
    data = json.loads(path.read_text())
    assert data["format"] == "esec-library/1" and data["mode"] == "sec"
    assert set(data) == {"format", "mode", "high", "low", "gap", "neighbours", "alignment",
                         "ratio", "meta", "templates"}
    assert data["templates"]["put"][0]["format"] == "esec/1"
    back = TemplateLibrary.load(path)
    assert back == lib
    esec = TRAINING["hide"][2]
    assert pc.predict(back, esec) == pc.predict(lib, esec)


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.update(format="esec-library/0"), "format"),
    (lambda d: d.update(mode="fast"), "mode"),
    (lambda d: d.pop("high"), "high"),
    (lambda d: d.update(low="low"), "low"),
    (lambda d: d.update(low=95.0, high=90.0), "low"),
    (lambda d: d.update(meta=[1]), "meta"),
    (lambda d: d.update(alignment="elastic"), "alignment"),
    (lambda d: d.update(ratio=0.5), "ratio"),
    (lambda d: d.update(ratio="2"), "ratio"),
    (lambda d: d.update(templates={}), "templates"),
    (lambda d: d["templates"].update(put=[]), "templates.put"),
    (lambda d: d["templates"]["push"][1].update(format="esec/0"), "templates.push[1]"),
    (lambda d: d["templates"]["push"][0]["columns"][0].pop("tn"), "templates.push[0]"),
    (lambda d: d["templates"]["hide"][0].update(columns=[]), "templates.hide[0]"),
])
def test_bad_files_name_the_file_and_the_field(tmp_path, edit, field):
    path = tmp_path / "bad.json"
    data = library().to_json()
    edit(data)
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError) as err:
        TemplateLibrary.load(path)
    msg = str(err.value)
    assert str(path) in msg and repr(field) in msg and "\n" not in msg


def test_a_library_written_before_alignments_reads_as_columns(tmp_path):
    data = library().to_json()
    del data["alignment"], data["ratio"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    old = TemplateLibrary.load(path)
    assert old.alignment == "columns" and old.ratio == 1.0


def test_not_json_and_missing_files(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="bad.json.*format.*not JSON"):
        TemplateLibrary.load(path)
    with pytest.raises(ValueError, match="missing.json"):
        TemplateLibrary.load(tmp_path / "missing.json")


# ----------------------------------------------------------------------------- oracle

def test_oracle_column_by_hand():
    put, push, hide = (TRAINING[n][0] for n in CLASSES)
    assert pc.oracle_column(put, [push, hide], "esec") == 2
    assert pc.oracle_column(push, [put, hide], "esec") == 3
    assert pc.oracle_column(push, [put], "esec") == 2
    assert pc.oracle_column(put, [], "esec") == 0


def test_oracle_column_pads_and_can_be_never_unique():
    c0, c1 = column(0), column(1, GRASP)
    short = chain(c0, c1)
    longer = chain(c0, c1, column(2, GRASP, ssr={"1,G": "Be"}))  # SSR change only
    assert pc.oracle_column(longer, [short], "esec") == 2  # vs short's repeated column 1
    assert pc.oracle_column(short, [longer], "esec") is None  # short is longer's prefix
    assert pc.oracle_column(longer, [short], "sec") is None  # the SECs are equal
    again = chain(c0, c1, column(2, GRASP))  # equals short padded
    assert pc.oracle_column(again, [short], "esec") is None
    assert pc.oracle_column(short, [short], "esec") is None


@pytest.mark.parametrize("mode", ["esec", "sec"])
def test_oracle_columns_equal_oracle_column(mode):
    data = {**TRAINING, "twin": [TRAINING["push"][0], chain(*base("push")[:3])]}
    got = pc.oracle_columns(data, mode)
    assert len(got) == sum(len(v) for v in data.values())
    for (name, i), col in got.items():
        others = [c for n, chains in data.items() if n != name for c in chains]
        assert col == pc.oracle_column(data[name][i], others, mode)
    assert got[("put", 0)] == 2 and got[("twin", 0)] is None and got[("hide", 0)] == 3


def test_oracle_columns_on_300_random_chains():
    rng = np.random.default_rng(5)
    data = {}
    for c in range(10):
        stem = [column(0), column(1, GRASP)]
        data[f"c{c}"] = []
        for _ in range(30):
            cols = list(stem)
            for k in range(2, int(rng.integers(3, 9))):
                row = PAIRS[int(rng.integers(0, 4))]
                cols.append(column(k, {row: ("T", ("To", "Ab")[int(rng.integers(0, 2))], "S")}))
            data[f"c{c}"].append(chain(*cols))
    got = pc.oracle_columns(data, "esec")
    assert len(got) == 300
    for key in [("c0", 0), ("c3", 7), ("c9", 29)]:
        others = [x for n, chains in data.items() if n != key[0] for x in chains]
        assert got[key] == pc.oracle_column(data[key[0]][key[1]], others, "esec")


# ----------------------------------------------------------------------------- Drake

class GrowingChain(LeafSystem):
    """Test probe: outputs the columns of ``esec`` whose t has passed (the chain so far)."""

    def __init__(self, esec: Esec):
        super().__init__()
        self._esec = esec
        self.DeclareAbstractOutputPort("esec", lambda: AbstractValue.Make(Esec({}, ())),
                                       self._Calc, prerequisites_of_calc={self.time_ticket()})

    def _Calc(self, context, output):
        t = context.get_time()
        cols = tuple(c for c in self._esec.columns if c.t <= t + 1e-9)
        output.set_value(Esec(self._esec.roles, cols))


def test_predictor_in_a_diagram_decides_at_the_right_column_and_keeps_it():
    lib = library()
    esec = TRAINING["push"][2]
    builder = DiagramBuilder()
    source = builder.AddSystem(GrowingChain(esec))
    predictor = builder.AddSystem(Predictor(lib, frame_rate=30.0))
    builder.Connect(source.get_output_port(), predictor.GetInputPort("esec"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    context = predictor.GetMyContextFromRoot(simulator.get_context())
    port = predictor.GetOutputPort("prediction")
    seen = []
    for t in np.arange(0.05, 3.0, 0.1):
        simulator.AdvanceTo(t)
        p = port.Eval(context)
        seen.append((round(t, 2), p.action, p.column))
        if t < 3 * DT:
            assert p.action is None
        elif t > 3 * DT + 2 / 30:
            assert (p.action, p.column, p.t) == ("push", 3, 3 * DT)
    p = port.Eval(context)
    assert p == pc.predict(lib, esec)
    state = predictor.predict_state(context)
    assert state.columns_seen == 4  # stopped at the decision; columns 4+ never compared


def test_predictor_ports_and_unknown_output():
    lib = library(training={"a": TRAINING["push"], "b": TRAINING["push"]})
    predictor = Predictor(lib)
    assert predictor.num_input_ports() == 1 and predictor.num_output_ports() == 1
    assert predictor.get_input_port(0).get_name() == "esec"
    assert predictor.get_output_port(0).get_name() == "prediction"
    assert isinstance(predictor.get_input_port(0).Allocate().get_value(), Esec)
    context = predictor.CreateDefaultContext()
    assert context.num_abstract_states() == 1
    assert predictor.GetOutputPort("prediction").Eval(context) == Prediction(mode="esec")
    predictor.get_input_port(0).FixValue(context, TRAINING["push"][0])
    simulator = Simulator(predictor, context)
    simulator.AdvanceTo(1.0)
    p = predictor.GetOutputPort("prediction").Eval(context)
    assert p.action is None and len(p.similarities) == 5


def test_bench_update_runs():
    assert pc.bench_update(n_templates=20, k=4, repeats=3) > 0.0


def test_gap_rule_is_relative_to_the_leader():
    """The default calibration reads "dropped low" relative to the best class: every
    other class at least ``gap`` below it. Calibrated on the hand-built set it makes no
    leave-one-out error, and its library round-trips with its gap."""
    lib = pc.calibrate(TRAINING, "esec")
    assert lib.gap > 0 and lib.low == 100.0
    assert lib.meta["calibration"]["errors"] == 0
    means = np.array([99.0, 96.5, 50.0])
    assert pc._decide(means, 95.0, 100.0, 2.0) == 0
    assert pc._decide(means, 95.0, 100.0, 3.0) is None
    again = TemplateLibrary.from_json(json.loads(json.dumps(lib.to_json())), "x")
    assert again.gap == lib.gap


# ----------------------------------------------------------------------------- warped


def reference_warped_sim(a: Esec, template: Esec, k: int, mode: str = "esec") -> float:
    """Dynamic time warping by hand: the first k columns of ``a`` against every prefix of
    ``template``, steps (1, 1), (1, 0) and (0, 1), the last two costing WARP_STEP more,
    each cell pair the paper's summed diff; Sim = (1 - least cost / (10 k)) * 100."""
    subs = ("tn",) if mode == "sec" else ("tn", "ssr", "dsr")

    def cost(x, y):
        return sum(math.sqrt(sum(getattr(x, s)[r] != getattr(y, s)[r] for s in subs))
                   for r in range(len(PAIRS)))

    xs, ys = a.columns[:k], template.columns
    table = [[math.inf] * len(ys) for _ in xs]
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            before = 0.0 if i == j == 0 else min(
                table[i - 1][j - 1] if i and j else math.inf,
                table[i - 1][j] + WARP_STEP if i else math.inf,
                table[i][j - 1] + WARP_STEP if j else math.inf)
            table[i][j] = cost(x, y) + before
    return (1 - min(table[-1]) / (len(PAIRS) * k)) * 100


def warped(lib: TemplateLibrary) -> TemplateLibrary:
    return dataclasses.replace(lib, alignment="warped")


@pytest.mark.parametrize("mode", ["esec", "sec"])
def test_warped_class_means_equal_warping_by_hand(mode):
    lib = undecided(warped(library(mode)))
    for name in CLASSES:
        for esec in TRAINING[name]:
            a = esec.sec() if mode == "sec" else esec
            got = pc.predict(lib, a).similarities
            for k in range(1, len(a.columns) + 1):
                for c in CLASSES:
                    want = np.mean([reference_warped_sim(a, t.sec() if mode == "sec" else t,
                                                         k, mode)
                                    for t in lib.templates[c]])
                    assert got[k - 1][c] == pytest.approx(want, abs=1e-9)


def test_warped_similarity_is_never_below_the_paper_measure():
    """For a chain no longer than the template (the diagonal path is the paper's
    comparison), with or without a column repeated early (how a lift over the near
    distance looks)."""
    rng = np.random.default_rng(3)
    templates = [t for chains in TRAINING.values() for t in chains]
    for name in CLASSES:
        for esec in TRAINING[name]:
            cols = list(esec.columns)
            at = int(rng.integers(1, len(cols)))
            shifted = chain(*cols[:at], cols[at - 1], *cols[at:])
            for observed in (esec, shifted):
                for t in templates:
                    for k in range(1, min(len(observed.columns), len(t.columns)) + 1):
                        assert reference_warped_sim(observed, t, k) >= \
                            similarity(observed, t, columns=k) - 1e-9


def test_a_repeated_column_shifts_the_paper_measure_but_not_the_warped_one():
    """The put chain with its grasp column repeated (a stop on the way): the paper's
    measure compares every later column with the wrong one, the warped measure charges
    the one extra step only."""
    put = base("put")
    observed = chain(*put[:2], put[1], *put[2:])
    templates = {"put": (chain(*put),), "push": (chain(*base("push")),)}
    by_columns = TemplateLibrary("esec", ("put", "push"), templates, 1000.0, 0.0)
    by_warping = warped(by_columns)
    k = len(observed.columns)
    assert pc.predict(by_warping, observed).similarities[-1]["put"] == \
        pytest.approx((1 - WARP_STEP / (len(PAIRS) * k)) * 100)
    assert pc.predict(by_columns, observed).similarities[-1]["put"] < 90.0


def test_warped_calibration_and_round_trip(tmp_path):
    lib = pc.calibrate(TRAINING, "esec", alignment="warped")
    assert lib.alignment == "warped" and lib.meta["alignment"] == "warped"
    for name in CLASSES:
        for esec in TRAINING[name]:
            assert pc.predict(lib, esec).action in (name, None)
    path = tmp_path / "warped.json"
    save_library(lib, str(path))
    assert TemplateLibrary.load(path) == lib
    with pytest.raises(ValueError, match="alignment"):
        dataclasses.replace(lib, alignment="elastic")


def test_warped_sums_of_a_whole_chain_equal_the_column_by_column_predictor():
    """Calibration warps whole chains at once (similarity.warped_sums), the predictor one
    column at a time (warp_step): the same similarities."""
    from esec_drake.event_chain.similarity import sims_from_sums, warped_sums
    lib = undecided(warped(library()))
    arr = lib.arrays
    for esec in TRAINING["hide"] + TRAINING["put"]:
        codes = encode_columns(esec.columns, "esec", arr.vocab)
        sims = sims_from_sums(warped_sums(arr.columns, codes),
                              np.arange(1, len(codes) + 1))
        means = pc._class_means(sims, arr.bounds)
        got = pc.predict(lib, esec).similarities
        for k, row in enumerate(got):
            assert [row[c] for c in lib.classes] == pytest.approx(list(means[:, k]), abs=1e-9)



# ----------------------------------------------------------------------------- ratio


def test_the_distance_ratio_asks_a_distant_leader_for_a_larger_lead():
    """Leaders at 98 and at 88, each 4 points ahead: with the gap alone (ratio 1) both
    are decided; with ratio 2 the near leader (distances 2 and 6: 6 >= 2 * 2 + 1) still
    is, the distant one (12 and 16: 16 < 2 * 12 + 1) is not."""
    near, far = np.array([98.0, 94.0, 50.0]), np.array([88.0, 84.0, 50.0])
    for means in (near, far):
        assert pc._decide(means, 80.0, 100.0, 1.0) == 0
    assert pc._decide(near, 80.0, 100.0, 1.0, ratio=2.0) == 0
    assert pc._decide(far, 80.0, 100.0, 1.0, ratio=2.0) is None
    assert pc._decide(np.array([88.0, 75.0]), 80.0, 100.0, 1.0, ratio=2.0) == 0  # 25 >= 25


@pytest.mark.parametrize("ratio", [1.0, 1.5, 3.0])
def test_calibration_with_a_ratio_matches_the_library_predictions(ratio):
    """The grid search counts with the ratio exactly what the calibrated library then
    does: its leave-one-out errors and unknowns are those of predicting every training
    chain without itself."""
    lib = pc.calibrate(TRAINING, "esec", ratio=ratio)
    assert lib.ratio == ratio and lib.meta["ratio"] == ratio
    wrong = unknown = 0
    for name, chains in TRAINING.items():
        for i, esec in enumerate(chains):
            rest = {c: tuple(t for j, t in enumerate(v) if (c, j) != (name, i))
                    for c, v in lib.templates.items()}
            got = pc.predict(dataclasses.replace(lib, templates=rest), esec).action
            wrong += got not in (None, name)
            unknown += got is None
    cal = lib.meta["calibration"]
    assert (cal["errors"], cal["unknown"]) == (wrong, unknown)
    with pytest.raises(ValueError, match="ratio"):
        dataclasses.replace(lib, ratio=0.9)

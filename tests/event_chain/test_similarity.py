"""The paper's similarity measure (Materials and Methods, "Similarity Measure"), by hand.

Per pair row i and column j, D1/D2/D3 are 1 where the T/N / SSR / DSR cells differ,
diff = sqrt(D1 + D2 + D3), the shorter chain repeats its last column, Dis = mean of diff
over the 10 rows and P = max(n, m) columns, Sim = (1 - Dis) * 100.
"""
from __future__ import annotations

import math

import pytest

from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn
from esec_drake.event_chain.similarity import encode_columns, similarity

ROW = {p: i for i, p in enumerate(PAIRS)}


def column(k, tn=None, ssr=None, dsr=None) -> EsecColumn:
    """A column with every cell N / Ab / S except the {pair: value} given."""
    def sub(default, changes):
        cells = [default] * len(PAIRS)
        for pair, value in (changes or {}).items():
            cells[ROW[pair]] = value
        return tuple(cells)
    return EsecColumn(k / 30, k, sub("N", tn), sub("Ab", ssr), sub("S", dsr))


def chain(*columns) -> Esec:
    roles = {"H": "hand", "1": "cube", "2": None, "3": None, "G": "table"}
    return Esec(roles, tuple(columns), 1.0)


A = chain(column(0), column(30, tn={"H,1": "T"}, ssr={"H,1": "To"}, dsr={"H,1": "HT"}))


def test_identical_chains_are_100():
    assert similarity(A, A) == pytest.approx(100.0)
    assert similarity(A, A, sec=True) == pytest.approx(100.0)
    copy = chain(*[EsecColumn(c.t + 5, c.frame + 7, c.tn, c.ssr, c.dsr) for c in A.columns])
    assert similarity(A, copy) == pytest.approx(100.0)  # times and frames do not count


def test_one_differing_tn_cell_in_two_columns_is_95():
    b = chain(column(0), column(30, tn={"H,1": "N"}, ssr={"H,1": "To"}, dsr={"H,1": "HT"}))
    # diff = sqrt(1 + 0 + 0) = 1 in one of 10 x 2 cells: Dis = 1/20.
    assert similarity(A, b) == pytest.approx(95.0)
    assert similarity(A, b, sec=True) == pytest.approx(95.0)
    assert similarity(b, A) == pytest.approx(95.0)


def test_a_cell_differing_in_all_three_sub_rows_counts_sqrt_3():
    b = chain(column(0), column(30))
    assert similarity(A, b) == pytest.approx((1 - math.sqrt(3) / 20) * 100)
    assert similarity(A, b, sec=True) == pytest.approx(95.0)  # the SEC sees T/N only


def test_two_sub_rows_count_sqrt_2_and_ssr_or_dsr_alone_count_1():
    b = chain(column(0), column(30, tn={"H,1": "T"}))  # SSR and DSR differ
    assert similarity(A, b) == pytest.approx((1 - math.sqrt(2) / 20) * 100)
    assert similarity(A, b, sec=True) == pytest.approx(100.0)
    c = chain(column(0), column(30, tn={"H,1": "T"}, ssr={"H,1": "To"}))  # DSR only
    assert similarity(A, c) == pytest.approx(95.0)
    # Two rows differing by one sub-row each: (1 + 1) / 20.
    d = chain(column(0, dsr={"H,G": "GC"}), column(30, tn={"H,1": "T"}, ssr={"H,1": "To"}))
    assert similarity(A, d) == pytest.approx(90.0)


def test_every_cell_differing_in_every_sub_row_is_the_minimum():
    x = chain(column(0))
    y = chain(EsecColumn(0.0, 0, ("T",) * 10, ("Be",) * 10, ("MA",) * 10))
    assert similarity(x, y) == pytest.approx((1 - math.sqrt(3)) * 100)
    assert similarity(x, y, sec=True) == pytest.approx(0.0)


def test_the_shorter_chain_repeats_its_last_column():
    third = column(60, tn={"H,1": "N"}, ssr={"H,1": "To"}, dsr={"H,1": "HT"})
    longer = chain(*A.columns, third)
    # A is padded with its column 1, which differs from `third` in one T/N cell: 1/30.
    assert similarity(A, longer) == pytest.approx((1 - 1 / 30) * 100)
    assert similarity(longer, A) == pytest.approx((1 - 1 / 30) * 100)
    same_as_last = chain(*A.columns, A.columns[-1], A.columns[-1])
    assert similarity(A, same_as_last) == pytest.approx(100.0)
    # Padding repeats the last column, not zeros and not the first column.
    one = chain(A.columns[-1])
    assert similarity(one, A) == pytest.approx((1 - math.sqrt(3) / 20) * 100)
    assert encode_columns(A.columns, "esec").shape == (2, 10, 3)
    assert encode_columns(A.columns, "sec").shape == (2, 10, 1)


def test_columns_k_compares_only_the_first_k():
    b = chain(*A.columns, column(60, tn={"1,G": "T"}))
    c = chain(*A.columns, column(60, tn={"1,G": "N"}))
    assert similarity(b, c) == pytest.approx((1 - 1 / 30) * 100)
    assert similarity(b, c, columns=2) == pytest.approx(100.0)
    assert similarity(b, c, columns=3) == pytest.approx((1 - 1 / 30) * 100)
    assert similarity(b, c, columns=1) == pytest.approx(100.0)
    # A chain with fewer than k columns is padded up to the other's k.
    assert similarity(A, b, columns=3) == similarity(A, b)
    assert similarity(A, chain(column(0), column(30)), columns=1) == pytest.approx(100.0)


def test_an_empty_chain_raises():
    empty = chain()
    with pytest.raises(ValueError):
        similarity(empty, A)
    with pytest.raises(ValueError):
        similarity(A, empty, sec=True)
    with pytest.raises(ValueError):
        similarity(A, A, columns=0)


def test_the_matrix_is_similarity_of_every_pair():
    """similarity_matrix: the paper's measure of each pair, chains of different lengths
    (padded pairwise, not to the longest of all), ESEC and SEC."""
    import numpy as np

    from esec_drake.event_chain.similarity import similarity_matrix
    rng = np.random.default_rng(4)
    values = {"tn": ("N", "T"), "ssr": ("Ab", "To", "Ar"), "dsr": ("S", "HT", "MA")}
    chains = []
    for n in (1, 2, 3, 5, 8):
        cols = [column(30 * k, **{sub: {p: str(rng.choice(v)) for p in PAIRS if rng.random() < 0.3}
                                  for sub, v in values.items()}) for k in range(n)]
        chains.append(chain(*cols))
    for sec in (False, True):
        m = similarity_matrix(chains, sec=sec)
        for i, a in enumerate(chains):
            for j, b in enumerate(chains):
                assert m[i, j] == pytest.approx(similarity(a, b, sec=sec), abs=1e-9)
    assert np.allclose(np.diag(similarity_matrix(chains)), 100.0)
    with pytest.raises(ValueError):
        similarity_matrix([A, chain()])

"""Text rendering of an event chain (esec_drake.event_chain.esec_table)."""
from __future__ import annotations

import pytest

from esec_drake.event_chain.esec_table import format_esec
from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn

LABEL = 12  # "R12 " + 8 characters of pair name


def column(t, tn, ssr, dsr) -> EsecColumn:
    return EsecColumn(t, int(round(t * 30)), tuple(tn), tuple(ssr), tuple(dsr))


def sample() -> Esec:
    """Three columns; in C1 H,1 becomes T/To/HT; in C2 H,1's DSR becomes MT."""
    c0 = column(0.0, ["U"] * 3 + ["N"] + ["U"] * 6, ["U"] * 3 + ["Ab"] + ["U"] * 6,
                ["U"] * 3 + ["S"] + ["U"] * 6)
    c1 = column(1.0, ["T", "U", "U", "N", "U", "U", "T", "U", "U", "U"],
                ["To", "U", "U", "Ab", "U", "U", "To", "U", "U", "U"],
                ["HT", "U", "U", "S", "U", "U", "HT", "U", "U", "U"])
    c2 = column(2.5, c1.tn, c1.ssr, ("MT",) + c1.dsr[1:6] + ("MT",) + c1.dsr[7:])
    return Esec({"H": "hand", "1": "cube", "2": None, "3": None, "G": "table"},
                (c0, c1, c2), 3.25)


def rows(text: str, count: int) -> dict[str, tuple[str, list[str]]]:
    """{"R1": ("H,1", [cell of C0, C1, ...]), ...}, cells cut at their fixed width."""
    lines = text.splitlines()
    header = lines[0]
    width = (len(header) - LABEL) // count
    assert header.split() == [f"C{k}" for k in range(count)]
    out = {}
    for line in lines:
        if line.startswith("R"):
            name, pair = line[:4].strip(), line[4:LABEL].strip()
            cells = [line[LABEL + k * width:LABEL + (k + 1) * width].strip()
                     for k in range(count)]
            assert len(line) == LABEL + count * width
            out[name] = (pair, cells)
    return out


def test_rows_R1_to_R30_with_pair_names():
    esec = sample()
    text = format_esec(esec)
    table = rows(text, 3)
    assert list(table) == [f"R{i}" for i in range(1, 31)]
    assert [table[f"R{i}"][0] for i in range(1, 31)] == list(PAIRS) * 3
    lines = text.splitlines()
    assert [line for line in lines if line.startswith("--")] == ["-- T/N", "-- SSR", "-- DSR"]
    assert lines[1].split() == ["t", "[s]", "0.00", "1.00", "2.50"]
    assert lines[-1] == "roles: H=hand, 1=cube, G=table; Tot = 3.25 s; 3 columns"


def test_unchanged_cells_are_blank():
    esec = sample()
    table = rows(format_esec(esec), 3)
    assert table["R1"][1] == ["U", "T", ""]       # H,1 T/N
    assert table["R4"][1] == ["N", "", ""]        # H,G never changes
    assert table["R11"][1] == ["U", "To", ""]     # H,1 SSR
    assert table["R21"][1] == ["U", "HT", "MT"]   # H,1 DSR
    assert table["R27"][1] == ["U", "HT", "MT"]   # 1,G DSR
    assert table["R30"][1] == ["U", "", ""]
    for name, (_, cells) in table.items():
        assert cells[0] != ""  # the first column is always written


def test_fill_writes_every_cell():
    esec = sample()
    table = rows(format_esec(esec, fill=True), 3)
    for sub, offset in (("tn", 0), ("ssr", 10), ("dsr", 20)):
        for i in range(10):
            assert table[f"R{offset + i + 1}"][1] == [getattr(c, sub)[i] for c in esec.columns]


@pytest.mark.parametrize("fill", [False, True])
def test_sec_shows_only_the_tn_rows(fill):
    esec = sample()
    text = format_esec(esec, sec=True, fill=fill)
    table = rows(text, 3)
    assert list(table) == [f"R{i}" for i in range(1, 11)]
    assert [pair for pair, _ in table.values()] == list(PAIRS)
    assert [line for line in text.splitlines() if line.startswith("--")] == ["-- T/N"]
    assert table["R1"][1] == (["U", "T", "T"] if fill else ["U", "T", ""])


def test_long_labels_widen_the_columns_and_no_tot_while_observing():
    esec = sample()
    wide = EsecColumn(3.0, 90, esec.columns[-1].tn, ("Longest",) + esec.columns[-1].ssr[1:],
                      esec.columns[-1].dsr)
    esec = Esec(esec.roles, esec.columns + (wide,), None)
    text = format_esec(esec)
    table = rows(text, 4)
    assert table["R11"][1] == ["U", "To", "", "Longest"]
    assert text.splitlines()[-1] == "roles: H=hand, 1=cube, G=table; 4 columns"

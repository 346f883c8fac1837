"""The README's tables that mirror the vocabulary list what the code has, with its defaults."""

from __future__ import annotations

import re
from pathlib import Path

from sprag_atlas import vocabulary as V

README = Path(__file__).resolve().parents[1] / "README.md"


def _section(title: str) -> str:
    text = README.read_text(encoding="utf-8")
    found = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert found, title
    return found.group(1)


def _rows(section: str, header: str) -> list[list[str]]:
    """The cells of the rows of the table whose header row starts with ``header``."""
    lines = section.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_the_nonlinear_atlas_tables_are_the_vocabularys():
    section = _section("The nonlinear atlas: stick-slip over whole grids")
    outputs = [r[0].strip("`") for r in _rows(section, "| output |")]
    assert outputs == list(V.NONLINEAR_OUTPUTS)
    response = _rows(section, "| output |")[0][1]
    assert [f for f in V.RESPONSE_FLAGS if f"`{f}`" not in response] == []
    keys = {r[0].strip("`"): r[1].strip("`") for r in _rows(section, "| key |")}
    assert list(keys) == list(V.NONLINEAR_KEYS)
    for name, key in V.NONLINEAR_KEYS.items():
        if isinstance(key.default, str):
            assert keys[name] == key.default, name
        else:
            assert float(keys[name]) == key.default, name

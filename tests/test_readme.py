"""The README (and the docs pages its long tables moved to) list what the code has, with its defaults."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import readme_blocks as rb
from sprag_atlas import vocabulary as V

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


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
    # (issue 29: the tables moved from the README into the docs page of the nonlinear atlas)
    section = (ROOT / "docs" / "commands" / "nonlinear-atlas.md").read_text(encoding="utf-8")
    outputs = [r[0].strip("`") for r in _rows(section, "| output |")]
    assert outputs == list(V.NONLINEAR_OUTPUTS)
    response = _rows(section, "| output |")[0][1]
    assert [f for f in V.RESPONSE_FLAGS if f"`{f}`" not in response] == []
    keys = {r[0].strip("`"): r[1].strip("`") for r in _rows(section, "| key |")}
    assert list(keys) == list(V.NONLINEAR_KEYS)
    for name, key in V.NONLINEAR_KEYS.items():
        if key.default is None:  # chosen at run time: the vocabulary's words for it
            assert keys[name].replace("→", "->") == key.default_text, name
        elif isinstance(key.default, str):
            assert keys[name] == key.default, name
        else:
            assert float(keys[name]) == key.default, name


# ---------------------------------------------------------------- the README as a guide (issue 29 item 1)
TEXT = README.read_text(encoding="utf-8")
BLOCKS = rb.blocks(TEXT)
#: a command's options that take the file it writes
OUTPUT_FLAGS = ("-o", "--output", "--site-dir")


def _commands(block: rb.Block) -> list[list[str]]:
    text = block.text.replace("\\\n", " ")
    out = []
    for line in text.splitlines():
        line = line.split(" #", 1)[0]
        for part in re.split(r"&&|;|\|", line):
            if part.strip() and not part.strip().startswith("#"):
                out.append(shlex.split(part.replace("&", " ")))
    return out


def _writes(words: list[str]) -> list[str]:
    out = [words[i + 1] for i, w in enumerate(words[:-1]) if w in OUTPUT_FLAGS]
    out += [words[i + 1] for i, w in enumerate(words[:-1]) if w == ">"]
    return out


def test_the_readme_is_a_short_guide():
    assert len(TEXT.split()) <= 4000
    assert "*The onset of friction-induced vibration and spragging*" in " ".join(TEXT.split())
    sections = re.findall(r"^## (.+)$", TEXT, re.M)
    for wanted in ("Quick start", "Reading a map", "A design session", "Commands"):
        assert wanted in sections, wanted
    assert sections.index("Reading a map") < sections.index("A design session") < sections.index("Commands")


def test_the_quick_start_has_the_two_blocks_ci_runs():
    first, second = rb.quick_start(TEXT)
    assert "pip install ." in first.text and "sprag-atlas atlas -o atlas" in first.text
    assert "pytest" in second.text and "[test,docs]" in second.text


def test_every_block_writes_files_of_its_own_and_reads_only_what_exists():
    made: dict[str, int] = {}
    for block in BLOCKS:
        assert "..." not in block.text, f"line {block.line}: a placeholder"
        for words in _commands(block):
            if not words:
                continue
            for name in _writes(words):
                assert name not in made, f"line {block.line}: {name} is written again (first at {made[name]})"
                made[name] = block.line
            if words[0] != "sprag-atlas":
                continue
            reads = [w for w in words[2:] if re.search(r"\.(nc|toml)$", w) and w not in _writes(words)]
            for name in reads:
                assert name in made or (ROOT / name).is_file() or name.startswith("/opt/"), \
                    f"line {block.line}: {name} is read before any block makes it"


def test_the_cluster_block_stops_what_it_starts():
    (cluster,) = [b for b in BLOCKS if b.needs == "cluster"]
    started = re.findall(r"& (\w+)=\$!", cluster.text)
    assert len(started) == cluster.text.count("& ") >= 2
    kill = re.search(r"^kill (.+)$", cluster.text, re.M)
    assert kill and sorted(re.findall(r'"\$(\w+)"', kill.group(1))) == sorted(started)
    assert [b.needs for b in BLOCKS if b.needs] == ["cluster", "container"]


def test_the_blocks_ci_runs_are_every_block_but_the_marked_ones():
    run = rb.to_run(TEXT, after_quick_start=True)
    quick = rb.quick_start(TEXT)
    assert len(run) + len(quick) + 2 == len(BLOCKS)
    script = rb.script(TEXT, after_quick_start=True)
    assert script.startswith("set -eo pipefail\n") and all(b.text.strip() in script for b in run)
    assert "docker " not in script and "dask scheduler" not in script

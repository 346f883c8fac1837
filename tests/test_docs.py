"""The documentation site (mkdocs.yml, docs/; issue 29 item 2).

* it builds with warnings as errors (``mkdocs build --strict``: a broken link or anchor,
  a page left out of the navigation, a docstring mkdocstrings cannot read all fail);
* every ``Parameters`` entry of the API reference's objects gives its units in brackets;
* every command of the CLI has its page;
* the README and the pages never contradict: each fact below (a default, a limit, a
  range, a list) is read from the code, and every place the README or a page states it
  must state that value -- so they agree with the code and with each other.

The build needs the ``docs`` extra (``pip install -e '.[test,docs]'``, the README's test
command); without it those tests are skipped, with the reason.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from sprag_atlas import vocabulary as V

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = {str(p.relative_to(ROOT)): p.read_text(encoding="utf-8") for p in sorted(DOCS.rglob("*.md"))}
TEXTS = {"README.md": (ROOT / "README.md").read_text(encoding="utf-8"), **PAGES}


def _needs(module: str):
    try:
        __import__(module)
    except ImportError:
        pytest.skip(f"{module} is not installed (the docs extra: pip install -e '.[test,docs]')")


def test_the_site_builds_with_warnings_as_errors(tmp_path):
    _needs("mkdocs")
    _needs("mkdocstrings")
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stderr[-4000:]
    assert (tmp_path / "site" / "api" / "index.html").is_file()
    api = (tmp_path / "site" / "api" / "index.html").read_text(encoding="utf-8")
    assert "critical_sigma_1dof" in api and "Parameters" in api  # generated from the docstrings


def _api_objects() -> list[str]:
    """The dotted paths the API reference documents (its ::: lines and their members)."""
    out = []
    lines = PAGES["docs/api.md"].splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^::: ([\w.]+)", line)
        if not m:
            continue
        members = []
        for follow in lines[i + 1:]:
            if follow.startswith(":::") or follow.startswith("#"):
                break
            mm = re.match(r"^\s+- (\w+)$", follow)
            if mm:
                members.append(mm.group(1))
        out += [f"{m.group(1)}.{n}" for n in members] if members else [m.group(1)]
    return out


def test_every_parameter_of_the_api_reference_has_its_units():
    _needs("griffe")
    import griffe

    package = griffe.load("sprag_atlas", search_paths=[str(ROOT)], docstring_parser="numpy")
    checked = 0
    for path in _api_objects():
        obj = package[path[len("sprag_atlas."):]]
        for member in [obj] + ([m for m in obj.members.values() if m.is_function] if obj.is_class else []):
            if member.docstring is None:
                continue
            for section in member.docstring.parse("numpy"):
                if section.kind.value != "parameters":
                    continue
                for p in section.value:
                    checked += 1
                    assert re.search(r"\[[^\]]+\]", p.description), f"{path}: {p.name}: no units: {p.description!r}"
    assert checked >= 30


def test_the_api_entry_points_have_numpydoc_parameters():
    from sprag_atlas.api import point
    from sprag_atlas.api import sweep

    for fn in (point, sweep):
        assert "\n    Parameters\n    ----------\n" in fn.__doc__, fn.__name__


def test_every_command_has_its_page():
    import typer

    from sprag_atlas.cli import app

    group = typer.main.get_command(app) if isinstance(app, typer.Typer) else app
    pages = "\n".join(t for n, t in PAGES.items() if n.startswith("docs/commands/"))
    for name in group.commands:
        assert re.search(rf"^# .*`?(sprag-atlas )?{name}\b", pages, re.M), name


# ---------------------------------------------------------------- one fact, one value
def _linear_outputs() -> str:
    return ", ".join(o for o in V.OUTPUTS if o not in V.NONLINEAR_OUTPUTS)


#: (what, pattern with one group, the value from the code); every match in the README
#: and in every page must be the value, and each is stated somewhere in the pages
FACTS = [
    ("the grid-size limit", r"`--max-points N` \| [^|]+\| ([\d ]+) \|", lambda: f"{2 * 10**9:,}".replace(",", " ")),
    ("the grid-size limit", r"([\d ]{13}) by default", lambda: f"{2 * 10**9:,}".replace(",", " ")),
    ("the worker threads", r"worker threads of the local scheduler, 1 … (\d+)", lambda: str(_max_workers())),
    ("the linear outputs", r"outputs among `([^`]+)`", _linear_outputs),
    ("the default mu0", r"`mu0 = ([\d.]+)`", lambda: f"{V.DEFAULTS['mu0']:g}"),
    ("the default sigma", r"`sigma = ([\d.]+)`", lambda: f"{V.DEFAULTS['sigma']:g}"),
    ("the default beta", r"`beta = ([\d.]+)` \(no friction", lambda: f"{V.DEFAULTS['beta']:g}"),
    ("the default gamma", r"`gamma = ([\d.]+)`", lambda: f"{V.DEFAULTS['gamma']:g}"),
    ("the traced tolerance", r"`--tol T` \| [^|]+\| ([^|\s]+) \|", lambda: f"{_tol():g}"),
    ("the CSV row limit", r"more than \*\*([\d,]+) rows\*\*", lambda: f"{_max_rows():,}"),
]


def _max_workers() -> int:
    from sprag_atlas.executors import MAX_WORKERS

    return MAX_WORKERS


def _tol() -> float:
    from sprag_atlas.trace.tracer import DEFAULT_TOL

    return DEFAULT_TOL


def _max_rows() -> int:
    from sprag_atlas import export

    return export.MAX_ROWS


@pytest.mark.parametrize("what, pattern, value", FACTS, ids=[f[0] + f" ({i})" for i, f in enumerate(FACTS)])
def test_the_readme_and_the_pages_state_each_fact_as_the_code(what, pattern, value):
    found = {name: re.findall(pattern, text) for name, text in TEXTS.items()}
    assert any(found[n] for n in PAGES), f"{what}: stated in no page"
    for name, values in found.items():
        for v in values:
            assert " ".join(v.split()) == value(), f"{name}: {what} is {v!r}, the code's is {value()!r}"


RANGE = re.compile(r"(?<![\w.])((?:beta = 0 or )?[\d.e+-]+ <= \|?(\w+)\|? <= [\d.e+-]+(?: degrees)?)")
NUMBER = re.compile(r"(?<![\w.])\d[\d.]*(?:e[+-]?\d+)?")


def test_every_supported_range_stated_is_the_vocabularys():
    stated = 0
    for name, text in TEXTS.items():
        for whole, param in RANGE.findall(text):
            if param in V.PARAMETERS:
                stated += 1
                assert whole in V.PARAMETERS[param].range_text, f"{name}: {whole!r}; the vocabulary: " \
                                                                f"{V.PARAMETERS[param].range_text!r}"
        # the table of supported ranges: its numbers are the vocabulary's ends
        for param, cell in re.findall(r"^\| `(\w+)` \| ([^|]*(?:\\\|[^|]*)*) \| (?:the|as|μ0|sinθ|beyond)", text, re.M):
            if param not in V.PARAMETERS:
                continue
            stated += 1
            p = V.PARAMETERS[param]
            numbers = [float(n) for n in NUMBER.findall(re.sub(r"\(.*?\)", "", cell))]
            ends = [p.high] if param == "eps" else [p.low, 180.0, p.low] if param == "theta" else [p.low, p.high]
            assert [n for n in numbers if n != 0] == ends, f"{name}: {param}: {cell!r}; the vocabulary: {p.range_text!r}"
    assert stated >= len(V.PARAMETERS)


def test_the_nonlinear_keys_table_of_the_page_is_the_vocabularys():
    text = PAGES["docs/commands/nonlinear-atlas.md"]
    rows = re.findall(r"^\| `(\w+)` \| `?([^|`]+?)`? \|", text, re.M)
    keys = {k: v for k, v in rows if k in V.NONLINEAR_KEYS}
    assert list(keys) == list(V.NONLINEAR_KEYS)
    for name, key in V.NONLINEAR_KEYS.items():
        if key.default is None:  # chosen at run time: the page gives the vocabulary's words for it
            assert keys[name].replace("→", "->") == key.default_text, name
        else:
            assert (keys[name] == key.default) if isinstance(key.default, str) else float(keys[name]) == key.default

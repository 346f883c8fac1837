"""The package's layers: imports point one way, and no module sets process-wide state.

    errors, vocabulary <- models <- costs <- scenes, outputs <- store <- engine, simulate <- api <- plot <- cli

Read from the sources (every ``import``, at module level or inside a function), so a
lazy import cannot hide an upward dependency; and checked again at run time in a fresh
interpreter, where importing a lower layer must not load a higher one or matplotlib.
"""

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import sprag_atlas

PACKAGE = Path(sprag_atlas.__file__).resolve().parent

#: CLI glue that lives beside its layer (typer, registered by sprag_atlas.cli)
COMMANDS = {"sprag_atlas.commands.simulate", "sprag_atlas.commands.plot", "sprag_atlas.commands.verdict",
            "sprag_atlas.commands.trace", "sprag_atlas.commands.design"}
ABOVE_PLOT = ("sprag_atlas.cli", *sorted(COMMANDS))
#: what the physics layers may not import, beyond the package's upper layers
DRAWING_AND_CLI = ("matplotlib", "typer", "click")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _import_nodes(path: Path):
    """(module, names) of every import in ``path``: ``import a.b`` as ("a.b", ()), and
    ``from X import n, m`` as (X, ("n", "m")) with a relative X made absolute."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            yield from ((alias.name, ()) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            yield module, tuple(alias.name for alias in node.names)


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, absolute (relative imports resolved), with the
    names of ``from X import name`` as ``X.name`` too (it may be a submodule)."""
    found = set()
    for module, names in _import_nodes(path):
        found.add(module)
        found.update(f"{module}.{n}" for n in names)
    return found


SOURCES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _under(module: str, *prefixes: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def _offending(modules, forbidden):
    return {m: sorted(i for i in _imports(SOURCES[m]) if _under(i, *forbidden)) for m in modules
            if any(_under(i, *forbidden) for i in _imports(SOURCES[m]))}


def test_the_sources_were_found():
    assert {"sprag_atlas.cli", "sprag_atlas.engine", "sprag_atlas.models", "sprag_atlas.plot.maps",
            "sprag_atlas.plot.nonlinear", "sprag_atlas.simulate.integrate", "sprag_atlas.store"} <= set(SOURCES)
    # the resolution of relative imports, on a module known to use them
    assert {"sprag_atlas.plot.maps", "sprag_atlas.simulate.integrate"} <= _imports(SOURCES["sprag_atlas.plot.nonlinear"])


def test_lower_layers_import_neither_plot_nor_cli():
    lower = [m for m in SOURCES if not _under(m, "sprag_atlas.plot", "sprag_atlas.cli") and m not in COMMANDS
             and m not in ("sprag_atlas", "sprag_atlas.launch")]  # (the entry point sits above the CLI)
    assert "sprag_atlas.simulate.realise" in lower and "sprag_atlas.store" in lower
    assert _offending(lower, ("sprag_atlas.plot", *ABOVE_PLOT)) == {}


def test_plot_never_imports_the_cli():
    plot = [m for m in SOURCES if _under(m, "sprag_atlas.plot") and m not in COMMANDS]
    assert "sprag_atlas.plot.nonlinear" in plot and "sprag_atlas.plot.gallery" in plot
    assert _offending(plot, ABOVE_PLOT) == {}


def test_physics_layers_draw_nothing_and_parse_no_command_line():
    physics = [m for m in SOURCES if _under(m, "sprag_atlas.models", "sprag_atlas.simulate") and m not in COMMANDS]
    assert {"sprag_atlas.simulate.friction", "sprag_atlas.simulate.realise", "sprag_atlas.simulate.integrate",
            "sprag_atlas.models.one_dof"} <= set(physics)
    assert _offending(physics, DRAWING_AND_CLI) == {}
    # the paper's models: no engine, store, scenes, simulations or files above them
    models = [m for m in SOURCES if _under(m, "sprag_atlas.models")]
    assert _offending(models, ("sprag_atlas.scenes", "sprag_atlas.engine", "sprag_atlas.store", "sprag_atlas.plan",
                               "sprag_atlas.api", "sprag_atlas.simulate", "sprag_atlas.outputs", "dask", "xarray",
                               "netCDF4")) == {}


def test_the_physics_imports_no_scene_format():
    # models/ and simulate/ take numbers, not scenes (issue 26 item 2): before, simulate/table.py
    # imported scenes.py for the friction table's value check (now the vocabulary's)
    physics = [m for m in SOURCES if _under(m, "sprag_atlas.models", "sprag_atlas.simulate")]
    assert "sprag_atlas.simulate.table" in physics
    assert _offending(physics, ("sprag_atlas.scenes", "sprag_atlas.outputs", "sprag_atlas.store")) == {}


def _python(code: str, **env) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON object as its last line."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                          env={**os.environ, **env}, cwd=str(PACKAGE.parent))
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.timeout(300)
def test_every_module_imports():
    # every source file, in a fresh interpreter (none still names the old simulate.figures)
    code = ("import importlib, json\n"
            f"print(json.dumps([importlib.import_module(n).__name__ for n in {sorted(SOURCES)!r}]))\n")
    assert _python(code) == sorted(SOURCES)


@pytest.mark.timeout(300)
def test_importing_a_lower_layer_loads_no_higher_one():
    out = _python(
        "import json, sys\n"
        "import sprag_atlas.models, sprag_atlas.scenes, sprag_atlas.engine, sprag_atlas.store\n"
        "import sprag_atlas.simulate, sprag_atlas.simulate.integrate, sprag_atlas.api\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'typer')\n"
        "                        or m.startswith(('sprag_atlas.plot', 'sprag_atlas.cli', 'sprag_atlas.commands.simulate')))))\n"
    )
    assert out == []


@pytest.mark.timeout(300)
def test_importing_and_rendering_leave_the_users_backend_alone(tmp_path):
    # A notebook or GUI user's backend: "svg" stands in for it (headless, not Agg). Before,
    # importing plot/figures.py or simulate/figures.py ran matplotlib.use("Agg").
    out = _python(
        "import json, sys\n"
        "import matplotlib\n"
        "calls = []\n"
        "matplotlib.use = lambda *a, **k: calls.append(a)\n"
        "import sprag_atlas.plot, sprag_atlas.plot.maps, sprag_atlas.plot.figures, sprag_atlas.plot.nonlinear\n"
        "import sprag_atlas.plot.gallery, sprag_atlas.commands.plot, sprag_atlas.cli\n"
        "after_import = matplotlib.get_backend()\n"
        "from sprag_atlas.plot.nonlinear import FIGURES\n"
        f"FIGURES['fig14'].render({str(tmp_path / 'fig14.png')!r}, 'test')\n"
        "print(json.dumps({'calls': calls, 'after_import': after_import, 'after_render': matplotlib.get_backend(),\n"
        "                  'pyplot': 'matplotlib.pyplot' in sys.modules}))\n",
        MPLBACKEND="svg",
    )
    assert out == {"calls": [], "after_import": "svg", "after_render": "svg", "pyplot": False}
    # and the image is the one drawn under any other backend (here, this process's)
    from sprag_atlas.plot.nonlinear import FIGURES

    FIGURES["fig14"].render(tmp_path / "here.png", "test")
    assert (tmp_path / "fig14.png").read_bytes() == (tmp_path / "here.png").read_bytes()


def test_the_simulate_command_leaves_bad_input_to_the_package_handler(tmp_path):
    # registered on a bare Typer app, the command raises InputError (as plot/figure/atlas
    # do); the one line and exit code 2 come from sprag_atlas.cli's handler alone
    import typer
    from typer.testing import CliRunner

    from sprag_atlas.cli import app as package_app
    from sprag_atlas.errors import InputError
    from sprag_atlas.commands.simulate import register

    bare = typer.Typer()
    register(bare)

    @bare.callback()
    def _root():
        pass

    args = ["simulate", "--eps", "0.5", "--model", "3d", "-o", str(tmp_path / "bad.nc")]
    res = CliRunner().invoke(bare, args)
    assert isinstance(res.exception, InputError) and res.exception.field == "model"
    res = CliRunner().invoke(package_app, args)
    assert res.exit_code == 2 and res.output == "error: model: must be 1d or 2d, got '3d'\n"
    assert list(tmp_path.iterdir()) == []


#: The layers, lowest first (docs/architecture.md): a module imports only from its own
#: row or the rows above it.
LAYERS = (
    ("sprag_atlas.errors", "sprag_atlas.vocabulary"),
    ("sprag_atlas.models",),
    ("sprag_atlas.costs",),
    ("sprag_atlas.scenes", "sprag_atlas.outputs", "sprag_atlas.ending", "sprag_atlas.progress", "sprag_atlas.executors"),
    ("sprag_atlas.store",),
    ("sprag_atlas.engine", "sprag_atlas.plan", "sprag_atlas.simulate", "sprag_atlas.physical"),
    ("sprag_atlas.api", "sprag_atlas.design", "sprag_atlas.runs", "sprag_atlas.intervals", "sprag_atlas.export", "sprag_atlas.trace"),
    ("sprag_atlas.plot",),
    ("sprag_atlas.commands", "sprag_atlas.cli"),
    ("sprag_atlas.launch",),  # the console entry point: the CLI imported under a signal guard
)


def _rank(module: str) -> int | None:
    return next((r for r, row in enumerate(LAYERS) if _under(module, *row)), None)


def test_every_import_points_down_the_layer_table():
    unplaced = [m for m in SOURCES if m != "sprag_atlas" and _rank(m) is None]
    assert unplaced == []
    upward = {}
    for module in SOURCES:
        if module == "sprag_atlas":
            continue
        own = _rank(module)
        # "from sprag_atlas import __version__" reads the package root, which imports nothing
        ranks = {i: _rank(i) for i in _imports(SOURCES[module]) if i.startswith("sprag_atlas.")}
        up = sorted(i for i, r in ranks.items() if r is not None and r > own)
        if up:
            upward[module] = up
    assert upward == {}


def _targets(path: Path) -> set[str]:
    """The package's modules ``path`` imports (lazy imports included): ``from P import n``
    is module ``P.n`` where that is a module of the package, else ``P``."""
    found = set()
    for module, names in _import_nodes(path):
        subs = {f"{module}.{n}" for n in names} & set(SOURCES)
        found.update(subs)
        if len(subs) < len(names) or not names:
            found.add(module)
    return {m for m in found if m in SOURCES and m != _module_name(path)}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle_through_a_lazy_import():
    # the shape of the cycle there was: figures -> maps -> overlays (lazy) -> figures
    graph = {"figures": {"maps"}, "maps": {"overlays"}, "overlays": {"figures", "boundaries"}, "boundaries": set()}
    assert import_cycles(graph) == [["figures", "maps", "overlays"]]
    assert import_cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle_anywhere_lazy_imports_included():
    graph = {m: _targets(p) for m, p in SOURCES.items()}
    assert "sprag_atlas.plot.overlays" in graph["sprag_atlas.plot.maps"]
    assert "sprag_atlas.models.kernels" in graph["sprag_atlas.models"]  # (a lazy import, seen)
    assert import_cycles(graph) == []


def test_the_engine_imports_no_store():
    # the store is given to engine.run; the functions that open files (sweep_to_file,
    # sweep) are sprag_atlas.api's.  Before, engine.py imported the store.
    assert "sprag_atlas.store" in _imports(SOURCES["sprag_atlas.api"])
    assert _offending(["sprag_atlas.engine"], ("sprag_atlas.store", "xarray", "netCDF4")) == {}


def _jitted(node: ast.FunctionDef) -> bool:
    return any(any(word in ast.unparse(d) for word in ("njit", "overload")) for d in node.decorator_list)


def _long_bodies(limit: int = 60) -> dict[str, int]:
    """Functions (compiled kernels aside) whose body, docstring aside, is longer than ``limit`` lines."""
    out = {}
    for module, path in SOURCES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) or _jitted(node):
                continue
            body = node.body
            if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) and len(body) > 1:
                body = body[1:]
            lines = body[-1].end_lineno - body[0].lineno + 1
            # a compiled kernel made inside a function (a factory's) is not the function's body
            lines -= sum(n.end_lineno - n.lineno + 1 + len(n.decorator_list) for n in body
                         if isinstance(n, ast.FunctionDef) and _jitted(n))
            if lines > limit:
                out[f"{module}.{node.name}"] = lines
    return out


def test_bodies_fit_on_a_screen():
    assert _long_bodies() == {}
    assert _long_bodies(limit=1)  # (the measure sees bodies at all)

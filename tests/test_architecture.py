"""The layers of the package import one way only, no import cycle exists, and the public surface is
one explicit list (issue 9). An AST scan of src/epicycle: every import, at module level and inside
functions, except those under ``if TYPE_CHECKING:``.

Layers, lowest first (docs/architecture.md): a module may import its own package and any lower
layer, never a higher one nor another package of its own layer. The one exception is a result's
``plot...`` method, which may import the plots package when called (python-control's habit).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import epicycle

SRC = Path(epicycle.__file__).parent
LAYERS: list[tuple[str, ...]] = [
    ("_version", "errors"),
    ("limits",),
    ("files",),
    ("linalg", "workers"),
    ("gears", "kinematics"),
    ("stiffness", "supports"),
    ("model",),
    ("presets",),
    ("assembly",),
    ("kernel",),
    ("simulation",),
    ("analysis",),
    ("testing", "testing_orbits"),
    ("plots",),
    ("reproduce",),
    ("cli",),
    ("__main__",),
]
RANK = {name: i for i, names in enumerate(LAYERS) for name in names}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_package(name: str) -> bool:
    return (SRC.parent / Path(*name.split(".")) / "__init__.py").exists()


def _resolve(module: str, is_pkg: bool, node: ast.ImportFrom) -> list[str]:
    """The modules an ``from ... import ...`` loads (submodules where the names are modules)."""
    if node.level:
        base = module.split(".")
        base = base if is_pkg else base[:-1]
        base = base[: len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    out = []
    for alias in node.names:
        sub = f"{target}.{alias.name}"
        out.append(sub if _is_package(sub) or (SRC.parent / Path(*sub.split("."))).with_suffix(".py").exists()
                   else target)
    return out


class _Imports(ast.NodeVisitor):
    def __init__(self, module: str, is_pkg: bool) -> None:
        self.module, self.is_pkg = module, is_pkg
        self.found: list[tuple[str, str | None]] = []  # (target, enclosing function name)
        self._func: list[str] = []

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        if (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
                isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"):
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        self._func.append(node.name)
        self.generic_visit(node)
        self._func.pop()

    visit_AsyncFunctionDef = visit_FunctionDef  # type: ignore[assignment]

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name.startswith("epicycle"):
                self.found.append((alias.name, self._func[-1] if self._func else None))

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level or (node.module or "").startswith("epicycle"):
            for t in _resolve(self.module, self.is_pkg, node):
                self.found.append((t, self._func[-1] if self._func else None))


def _graph() -> dict[str, list[tuple[str, str | None]]]:
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        name = _module_name(path)
        visitor = _Imports(name, path.name == "__init__.py")
        visitor.visit(ast.parse(path.read_text(encoding="utf-8")))
        out[name] = visitor.found
    return out


GRAPH = _graph()


def _top(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_the_scan_sees_the_package():
    assert len(GRAPH) > 60 and "epicycle.analysis.response" in GRAPH
    assert ("epicycle.simulation", None) in GRAPH["epicycle.analysis.response"]
    assert all(_top(m) in RANK for m in GRAPH if m != "epicycle"), sorted({_top(m) for m in GRAPH} - set(RANK))


def test_no_import_cycle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t, _ in GRAPH.get(m, []):
            if t not in GRAPH:
                continue
            if state.get(t) == 1:
                cycle = stack[stack.index(t):] + [t]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in GRAPH:
        if m not in state:
            visit(m)


def test_no_module_imports_the_package_init():
    """Only the package itself names its own __init__ (a cycle at import time otherwise)."""
    offenders = [(m, t) for m, imports in GRAPH.items() for t, _ in imports if t == "epicycle" and m != "epicycle"]
    assert not offenders, offenders


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m != "epicycle"))
def test_layers_import_one_way(module):
    src = _top(module)
    for target, func in GRAPH[module]:
        dst = _top(target)
        if dst == src or target == "epicycle":
            continue
        lazy_plot = dst == "plots" and func is not None and func.startswith("plot") and src == "analysis"
        assert RANK[dst] < RANK[src] or lazy_plot, f"{module} imports {target} (layer {dst} is not below {src})"


def test_the_public_surface_is_one_explicit_list():
    """Every name of __all__ is importable from epicycle, and the list is the explicit re-exports."""
    tree = ast.parse((SRC / "__init__.py").read_text(encoding="utf-8"))
    explicit = {a.asname for node in tree.body if isinstance(node, ast.ImportFrom) for a in node.names
                if a.asname == a.name}
    assert set(epicycle.__all__) == explicit
    for name in epicycle.__all__:
        assert getattr(epicycle, name) is not None
    for analysis in ("static_equilibrium", "modal", "campbell", "simulate", "stroboscopic", "motion", "bifurcation",
                     "sweep", "reproduce_paper"):
        assert analysis in epicycle.__all__


def test_the_cli_calls_only_the_public_api():
    """The command modules import from epicycle only names the package exports (or CLI helpers)."""
    public = set(epicycle.__all__)
    helpers = {"check_speed_rpm", "MAX_HARMONICS", "MAX_SPEED_RPM", "MAX_SPEEDS", "progress_bar", "write_simulation",
               "write_sweep_maps", "save_figure", "PRESETS", "preset_parameters", "DIRECTIONS", "DEFAULT_HARMONICS",
               "__version__", "parse_value", "output_folder", "staged", "figure_bytes", "LONG_RUN_STEPS", "printable",
               "FIGURE_BYTES", "LYAPUNOV_PERIODS", "LYAPUNOV_DEFAULT", "MAX_PLANETS", "DEFAULT_LANES",
               "MAX_LANES", "check_lanes", "folder_lock", "grows", "keep_freed_memory",
               "finished_results", "LOCK_NAME"}
    for path in sorted((SRC / "cli").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:
                names = {a.name for a in node.names}
                assert names <= public | helpers, (path.name, names - public - helpers)


def test_matplotlib_backend_is_chosen_only_by_the_cli():
    users = [p.relative_to(SRC) for p in SRC.rglob("*.py") if "matplotlib.use(" in p.read_text(encoding="utf-8")]
    assert users == [Path("cli/__init__.py")]

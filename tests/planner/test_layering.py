"""The curve modules import one another in one direction only, in the order planner.curve draws;
the grid's modules likewise, in the order GRID_LAYERS lists.

Each module's imports are read from its source (every import statement, also those inside
functions, which is where an import cycle likes to hide), and each module is imported first
and alone in a fresh interpreter, which is where a cycle shows itself as an ImportError. This
file imports no planner module at its top, so a cycle fails the tests named for it rather than
the collection of the whole file.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

#: Bottom first: each module may import, when it runs, only modules before it here.
LAYERS = (
    "planner.errors",
    "planner.checks",
    "planner.chebyshev",
    "planner.arclength",
    "planner.curvature",
    "planner.deviation",
    "planner.curvebase",
    "planner.bezier",
    "planner.smoothing",
    "planner.curve",
    "planner.tiebreak",
    "planner.clearance",
    "planner.climb",
)
#: The one name a module below planner.curve may import from above, for annotations only.
TYPE_ONLY = ("planner.curve", "Curve")

#: Found without importing the package (find_spec runs no code of a top-level package).
PACKAGE_DIR = Path(importlib.util.find_spec("planner").submodule_search_locations[0])


def source_of(module: str) -> str:
    return (PACKAGE_DIR / f"{module.removeprefix('planner.')}.py").read_text(encoding="utf-8")


def is_submodule(name: str) -> bool:
    return (PACKAGE_DIR / f"{name}.py").is_file() or (PACKAGE_DIR / name).is_dir()


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def planner_imports(source: str) -> tuple[set[str], set[tuple[str, str]]]:
    """The planner modules a module imports when it runs, and the ``(module, name)`` pairs it
    imports only for type checkers (under ``if TYPE_CHECKING:``). ``from planner import x``
    counts as ``planner.x`` when ``x`` is a submodule, as the package ``planner`` otherwise;
    relative imports are resolved against the package."""
    runtime: set[str] = set()
    type_only: set[tuple[str, str]] = set()

    def visit(node: ast.AST, typing_only: bool) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                visit(child, True)
            for child in node.orelse:
                visit(child, typing_only)
            return
        found: list[tuple[str, str]] = []
        if isinstance(node, ast.Import):
            found = [(alias.name, "") for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = "planner" if node.level else ""
            module = ".".join(part for part in (base, node.module or "") if part)
            for alias in node.names:
                if module == "planner" and is_submodule(alias.name):
                    found.append((f"planner.{alias.name}", ""))
                else:
                    found.append((module, alias.name))
        for module, name in found:
            if module == "planner" or module.startswith("planner."):
                if typing_only:
                    type_only.add((module, name))
                else:
                    runtime.add(module)
        for child in ast.iter_child_nodes(node):
            visit(child, typing_only)

    visit(ast.parse(source), False)
    return runtime, type_only


def test_the_reader_finds_an_import_hidden_in_a_function_and_tells_type_only_apart() -> None:
    source = (
        "from typing import TYPE_CHECKING\n"
        "from planner.errors import CurveError\n"
        "from . import checks\n"
        "if TYPE_CHECKING:\n"
        "    from planner.curve import Curve\n"
        "def make():\n"
        "    from planner.bezier import BezierCurve\n"
        "    import planner.smoothing\n"
    )
    runtime, type_only = planner_imports(source)
    assert runtime == {"planner.errors", "planner.checks", "planner.bezier", "planner.smoothing"}
    assert type_only == {("planner.curve", "Curve")}


def test_every_module_of_the_layers_exists_and_curve_draws_the_same_order() -> None:
    assert all((PACKAGE_DIR / f"{m.removeprefix('planner.')}.py").is_file() for m in LAYERS)
    docstring = ast.get_docstring(ast.parse(source_of("planner.curve")))
    drawn = [line.split()[0] for line in docstring.splitlines() if line.startswith("    planner.")]
    assert drawn == list(LAYERS)


def outside_the_curves() -> set[str]:
    """The planner modules outside the layers (the grid's and the solvers'): none imports a
    curve module (see test_no_other_planner_module_reaches_into_the_curve_modules), so a layer
    may import them without closing a cycle."""
    return {f"planner.{path.stem}" for path in PACKAGE_DIR.glob("*.py")
            if path.stem != "__init__"} - set(LAYERS)


@pytest.mark.parametrize("module", LAYERS)
def test_module_imports_only_modules_below_it(module: str) -> None:
    runtime, _ = planner_imports(source_of(module))
    below = set(LAYERS[: LAYERS.index(module)]) | outside_the_curves()
    assert runtime <= below, f"{module} imports {sorted(runtime - below)}, not below it"


@pytest.mark.parametrize("module", LAYERS)
def test_only_the_curve_protocol_is_imported_from_above_and_only_for_type_checkers(
    module: str,
) -> None:
    _, type_only = planner_imports(source_of(module))
    below = set(LAYERS[: LAYERS.index(module)])
    upward = {(source, name) for source, name in type_only if source not in below}
    assert upward <= {TYPE_ONLY}


def test_no_other_planner_module_reaches_into_the_curve_modules() -> None:
    """The grid and the solvers may raise planner.errors and use the input checks of
    planner.checks; nothing else of theirs touches the curves, so a module that does must be one
    of the layers (or the package, which sits on top of all)."""
    curves = set(LAYERS) - {"planner.errors", "planner.checks"}
    for path in sorted(PACKAGE_DIR.glob("*.py")):
        module = f"planner.{path.stem}"
        if module in LAYERS or path.stem == "__init__":
            continue
        runtime, type_only = planner_imports(path.read_text(encoding="utf-8"))
        reached = (runtime | {source for source, _ in type_only}) & curves
        assert not reached, f"{module} imports {sorted(reached)}: add it to the layers"


#: Run in a fresh interpreter: a bare package object stands in for planner/__init__.py (which
#: imports every layer), so that exactly the module named and what it imports get loaded.
ALONE = """
import importlib, json, sys, types
package = types.ModuleType("planner")
package.__path__ = [sys.argv[1]]
sys.modules["planner"] = package
importlib.import_module(sys.argv[2])
print(json.dumps(sorted(name for name in sys.modules if name.startswith("planner."))))
"""


@pytest.mark.parametrize("module", LAYERS)
def test_module_imports_first_and_alone_loading_only_modules_below_it(module: str) -> None:
    result = subprocess.run(
        [sys.executable, "-c", ALONE, str(PACKAGE_DIR), module],
        capture_output=True, text=True, check=False, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    loaded = set(json.loads(result.stdout))
    assert module in loaded
    assert loaded - {module} <= set(LAYERS[: LAYERS.index(module)]) | outside_the_curves()


#: What planner.curve exports besides its own names: the error its curves raise, which the
#: service imports from here.
CURVE_EXPORTS = {
    "CurveError": "planner.errors",
    "CURVE_KINDS": "planner.curve",
    "Curve": "planner.curve",
    "make_curve": "planner.curve",
}


def test_planner_curve_exports_its_api_and_the_error_of_its_curves() -> None:
    curve = importlib.import_module("planner.curve")
    assert sorted(curve.__all__) == sorted(CURVE_EXPORTS)
    for name, home in CURVE_EXPORTS.items():
        assert getattr(curve, name) is getattr(importlib.import_module(home), name)


#: The grid's modules, bottom first: each may import, when it runs, only those before it here
#: (and no curve module, see test_no_other_planner_module_reaches_into_the_curve_modules).
GRID_LAYERS = ("planner.errors", "planner.checks", "planner.moves", "planner.weights",
               "planner.lattice_weights", "planner.grid", "planner.zones", "planner.zoned_grid")


@pytest.mark.parametrize("module", GRID_LAYERS)
def test_grid_module_imports_only_modules_below_it(module: str) -> None:
    runtime, type_only = planner_imports(source_of(module))
    below = set(GRID_LAYERS[: GRID_LAYERS.index(module)])
    assert runtime <= below, f"{module} imports {sorted(runtime - below)}, not below it"
    assert not type_only


def test_the_package_exports_the_curve_api_beside_the_solvers() -> None:
    planner = importlib.import_module("planner")
    for name in ("make_curve", "Curve", "CurveError", "BezierCurve", "PiecewiseCurve",
                 "Waypoints", "summarize_curvature", "rank_by_curvature", "solve", "Grid"):
        assert name in planner.__all__
    assert planner.make_curve is planner.curve.make_curve
    assert planner.CurveError is planner.curve.CurveError
    assert all(hasattr(planner, name) for name in planner.__all__)

"""``mavlink``'s four parts import one way: ``mission`` (data) <- ``protocol`` (what both ends of
a link share) <- ``gcs`` (the ground station) and ``mock`` (the vehicle), with ``errors`` below
them all; and nothing in ``mavlink`` knows of ``planner`` or ``service``.

Every import statement counts, also those inside functions; the sources are parsed, not imported.
"""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest

MAVLINK_DIR = Path(importlib.util.find_spec("mavlink").submodule_search_locations[0])

#: The parts of mavlink each part may import (its own included).
MAY_IMPORT = {
    "errors": {"errors"},
    "mission": {"errors", "mission"},
    "protocol": {"errors", "mission", "protocol"},
    "gcs": {"errors", "mission", "protocol", "gcs"},
    "mock": {"errors", "mission", "protocol", "mock"},
}

MODULES = sorted(
    path for path in MAVLINK_DIR.rglob("*.py") if path != MAVLINK_DIR / "__init__.py"
)


def part_of(path: Path) -> str:
    """``mission`` for ``mavlink/mission/files/wpl.py``, ``errors`` for ``mavlink/errors.py``."""
    return path.relative_to(MAVLINK_DIR).parts[0].removesuffix(".py")


def imported_modules(path: Path, source: str | None = None) -> set[str]:
    """The absolute names of the modules the module at ``path`` imports (relative imports
    resolved), from its file or from ``source``."""
    package = ["mavlink", *path.relative_to(MAVLINK_DIR).parent.parts]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text() if source is None else source)):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, node.module] if node.module else base)
            found.add(module)
            found |= {f"{module}.{alias.name}" for alias in node.names}
    return found


def mavlink_parts(modules: set[str]) -> set[str]:
    """The parts of mavlink among ``modules`` (``mavlink.gcs.client`` -> ``gcs``)."""
    return {name.split(".")[1] for name in modules if name.startswith("mavlink.")} & set(MAY_IMPORT)


def test_every_module_belongs_to_a_part() -> None:
    assert MODULES
    assert {part_of(path) for path in MODULES} == set(MAY_IMPORT)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(MAVLINK_DIR)))
def test_imports_point_down_the_parts(path: Path) -> None:
    part = part_of(path)
    assert mavlink_parts(imported_modules(path)) <= MAY_IMPORT[part]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(MAVLINK_DIR)))
def test_mavlink_knows_nothing_of_planner_or_service(path: Path) -> None:
    tops = {name.partition(".")[0] for name in imported_modules(path)}
    assert not tops & {"planner", "service"}


def test_the_check_sees_an_upward_import() -> None:
    """The check itself: a mission module importing the ground station is caught."""
    model = MAVLINK_DIR / "mission" / "model.py"
    source = model.read_text() + "\ndef f():\n    from ..gcs import client\n"
    assert "gcs" in mavlink_parts(imported_modules(model, source))
    assert "gcs" not in mavlink_parts(imported_modules(model))

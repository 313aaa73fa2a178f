"""Routers live in ``service/routes/``, one per resource, and no router imports another.

What two routers share lives below them (``service.upload_requests``, ``service.routes.deps``,
``service.routes.models``, ...). A module is a router when it assigns ``router`` at its top
level; its imports are read from its source (every import statement, also those inside
functions), so nothing is imported to find them.
"""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest

#: Found without importing the package (find_spec runs no code of a top-level package).
SERVICE_DIR = Path(importlib.util.find_spec("service").submodule_search_locations[0])
ROUTES_DIR = SERVICE_DIR / "routes"
ROUTES_PACKAGE = "service.routes"


def defines_router(source: str) -> bool:
    """Whether a module assigns ``router`` at its top level (``router = APIRouter(...)``)."""
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, ast.AnnAssign) else []
        )
        if any(isinstance(target, ast.Name) and target.id == "router" for target in targets):
            return True
    return False


def routes_modules_imported(source: str) -> set[str]:
    """The modules of ``service.routes`` a module of that package imports, by their short
    names: ``import service.routes.x``, ``from service.routes import x``,
    ``from service.routes.x import y`` and the relative ``from . import x``, ``from .x import y``
    all count as ``x``."""
    found: set[str] = set()
    prefix = ROUTES_PACKAGE + "."
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found |= {
                alias.name.removeprefix(prefix).partition(".")[0]
                for alias in node.names
                if alias.name.startswith(prefix)
            }
        elif isinstance(node, ast.ImportFrom):
            if node.level == 1:
                module = node.module or ""
            elif node.level == 0 and node.module is not None and (
                node.module == ROUTES_PACKAGE or node.module.startswith(prefix)
            ):
                module = node.module.removeprefix(ROUTES_PACKAGE).removeprefix(".")
            else:
                continue
            if module:
                found.add(module.partition(".")[0])
            else:  # from service.routes import x, from . import x
                found |= {alias.name for alias in node.names}
    return found


def routers() -> dict[str, str]:
    """Each router module of ``service/routes/`` by its short name, with its source."""
    sources = {
        path.stem: path.read_text(encoding="utf-8") for path in sorted(ROUTES_DIR.glob("*.py"))
    }
    return {name: source for name, source in sources.items() if defines_router(source)}


def test_the_routers_are_found():
    # A checker that finds no router passes vacuously: these are the routers there are today.
    assert {"autopilot", "health", "missions", "plans", "views"} <= routers().keys()


@pytest.mark.parametrize("name", sorted(routers()))
def test_no_router_imports_another(name):
    others = routers().keys() - {name}
    assert routes_modules_imported(routers()[name]) & others == set(), (
        f"service/routes/{name}.py imports another router; move what they share below the "
        "routers (a module of service/, or routes/deps.py, routes/models.py)"
    )


def test_every_router_lives_in_routes():
    outside = [
        path.relative_to(SERVICE_DIR.parent).as_posix()
        for path in sorted(SERVICE_DIR.rglob("*.py"))
        if path.parent != ROUTES_DIR and defines_router(path.read_text(encoding="utf-8"))
    ]
    assert outside == []


@pytest.mark.parametrize(
    "source",
    [
        "from service.routes.missions import UploadRequest",
        "from service.routes import deps, missions",
        "import service.routes.missions",
        "import service.routes.missions as m",
        "from .missions import mission_of",
        "from . import missions",
        "def f():\n    from service.routes.missions import mission_of\n",
    ],
)
def test_the_checker_sees_every_spelling_of_an_import_of_a_router(source):
    assert "missions" in routes_modules_imported(source)


@pytest.mark.parametrize(
    "source",
    [
        "from service.routes.deps import StoreDep",
        "from service.routes import deps, models",
        "from service.upload_requests import UploadRequest",
        "import service.routes",
        "from ..uploads import UploadTracker",
    ],
)
def test_the_checker_lets_a_router_import_what_is_below_the_routers(source):
    assert routes_modules_imported(source) <= {"deps", "models"}

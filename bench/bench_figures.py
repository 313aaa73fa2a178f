"""The pictures: all four figures of a plan, cold and cached, against named baselines.

    python bench/bench_figures.py

Three real plans (``service.pipeline.make_plan``), all with objective ``pareto`` so that all
four figures apply: the paper's 4 x 4 example, a seeded random 100 x 100 grid (20,000 edges),
and that grid with 100 zones (33 exclusion circles, 66 cost squares, an inclusion fence), a
margin, 5 rally points and a fence return point. Budgets (issue 6): all four figures of the
4 x 4 plan in <= 0.5 s, of each 100 x 100 plan in <= 2 s. Every line prints curveplan's time
beside a baseline measured in the same run and the ratio (baseline / curveplan: above 1 means
curveplan is faster):

- cold, per figure and format: draw and encode with no cache, against the floor any
  matplotlib figure pays (one empty axes with a title and labels, saved the same way);
- the 100 x 100 grid figure against drawing its 20,000 edges the naive way, one ``plot`` call
  per edge (what a LineCollection and an image avoid);
- the zoned plan's map figures (grid, curve) against the same figures with its zones, rally
  points and return point left out of the request: what drawing 100 zones costs;
- cached: a repeated request for a figure answered by the per-app :class:`FigureCache`, and
  through the real HTTP route in-process, against the cold render it saves;
- once per process, the first figure also pays matplotlib's one-time start (fonts, caches):
  printed apart, not hidden in the averages.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable

import numpy as np
from fastapi.testclient import TestClient
from matplotlib.figure import Figure

from service import figures
from service.app import create_app
from service.pipeline import build_grid, make_plan
from service.routes.views import FigureCache
from service.schemas import PlanRequest, paper_example
from service.settings import Settings

BUDGET_S = {"paper 4 x 4": 0.5, "random 100 x 100": 2.0, "random 100 x 100, 100 zones": 2.0}
#: The figures that draw the zones.
MAP_FIGURES = ("grid", "curve")
FORMATS = ("png", "svg")


def seconds(function: Callable[[], object], repeat: int) -> float:
    """The median of ``repeat`` runs (the machine is shared: one run alone says little)."""
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def planned(request: dict) -> tuple[dict, dict]:
    model = PlanRequest.model_validate(request)
    return make_plan(model), json.loads(model.model_dump_json(by_alias=True))


def bare_figure(fmt: str) -> bytes:
    """The floor: one empty axes with a title and axis labels, saved as curveplan saves."""
    fig = Figure(figsize=(figures.FIGURE_WIDTH_IN, 6.0), dpi=figures.PNG_DPI)
    ax = fig.add_subplot()
    ax.set_title("title")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return figures.figure_bytes(fig, fmt)


def naive_grid(rows: int, cols: int) -> bytes:
    """The 100 x 100 grid's edges drawn one ``plot`` call each (no labels, no path)."""
    fig = Figure(figsize=(figures.FIGURE_WIDTH_IN, 6.0), dpi=figures.PNG_DPI)
    ax = fig.add_subplot()
    for r in range(rows):
        for c in range(cols):
            if r + 1 < rows:
                ax.plot([-c, -c], [r, r + 1], color="#9a9a9a", linewidth=0.5)
            if c + 1 < cols:
                ax.plot([-c, -c - 1], [r, r], color="#9a9a9a", linewidth=0.5)
    return figures.figure_bytes(fig, "png")


def duration(value: float) -> str:
    """Milliseconds, or microseconds for what a cache answers."""
    return f"{value * 1e3:9.2f} ms" if value >= 1e-4 else f"{value * 1e6:9.2f} µs"


def row(name: str, ours: float, baseline_name: str, baseline: float) -> None:
    print(f"  {name:<30} curveplan {duration(ours)}   {baseline_name:<32} "
          f"{duration(baseline)}   ratio {baseline / ours:9.1f}x")


def bench_plan(label: str, document: dict, request: dict, repeat: int) -> None:
    names = figures.applicable_figures(document)
    print(f"\n{label}: figures {', '.join(names)}")
    for fmt in FORMATS:
        floor = seconds(lambda fmt=fmt: bare_figure(fmt), repeat)
        total = 0.0
        for name in names:
            cold = seconds(lambda name=name, fmt=fmt: figures.render(name, document, request, fmt),
                           repeat)
            total += cold
            row(f"{name}.{fmt} cold", cold, "bare one-axes figure", floor)
        budget = BUDGET_S[label]
        print(f"  all four .{fmt} cold: {total * 1e3:.0f} ms, budget {budget * 1e3:.0f} ms "
              f"({total / budget:.0%} of it)")
    cache = FigureCache()
    for name in names:
        cache.get_or_make(("plan", name, "png"),
                          lambda name=name: figures.render(name, document, request, "png"))
    cold = seconds(lambda: figures.render("grid", document, request, "png"), repeat)
    cached = seconds(lambda: cache.get_or_make(("plan", "grid", "png"), bytes), 200)
    row("grid.png from the cache", cached, "grid.png cold", cold)


def hundred_zones() -> list[dict]:
    """An inclusion fence around the 100 x 100 grid and 99 zones on a 10 x 10 lattice inside
    it, nudged off the lattice: every third an exclusion circle, the others cost squares."""
    zones = [{"kind": "inclusion",
              "polygon_m": [[15, -15], [-1005, -15], [-1005, 1005], [15, 1005]]}]
    for i in range(99):
        east = -50.0 - 100.0 * (i % 10) - 3.0 * (i % 7)
        north = 50.0 + 100.0 * (i // 10) + 2.0 * (i % 5)
        if i % 3 == 0:
            zones.append({"kind": "exclusion",
                          "circle_m": {"center": [east, north], "radius_m": 12.0}})
        else:
            zones.append({"kind": "cost", "factor": {"time": 1.0 + i % 6, "distance": 1.5},
                          "polygon_m": [[east + 20, north - 20], [east - 20, north - 20],
                                        [east - 20, north + 20], [east + 20, north + 20]]})
    return zones


def bench_zones(document: dict, request: dict, repeat: int) -> None:
    """The zoned plan's map figures against the same figures without its zones and points."""
    bare = request | {"zones": [], "rally": [], "fence": {"return_point": None}}
    print(f"\nthe 100 x 100 plan's {len(request['zones'])} zones, {len(request['rally'])} "
          "rally points and return point")
    for fmt in FORMATS:
        for name in MAP_FIGURES:
            zoned = seconds(lambda name=name, fmt=fmt: figures.render(name, document, request,
                                                                      fmt), repeat)
            plain = seconds(lambda name=name, fmt=fmt: figures.render(name, document, bare, fmt),
                            repeat)
            row(f"{name}.{fmt} with its zones", zoned, "the same without them", plain)


def bench_route(document_request: dict, repeat: int) -> None:
    """A figure requested twice through the app, in-process: the second comes from the cache."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder, TestClient(create_app(Settings(
            database=f"{folder}/plans.sqlite3", autopilot_embedded=False))) as client:
        plan_id = client.post("/plan", json=document_request).json()["id"]
        url = f"/plans/{plan_id}/figures/curvature.svg"
        started = time.perf_counter()
        assert client.get(url).status_code == 200
        first = time.perf_counter() - started
        again = seconds(lambda: client.get(url), repeat * 10)
    print("\nthrough the HTTP route (in-process), the 100 x 100 plan's curvature.svg")
    row("GET again (cached)", again, "first GET (drawn)", first)


def main() -> None:
    paper_document, paper_request = planned(paper_example() | {"objective": "pareto"})
    big = {"grid": {"rows": 100, "cols": 100, "cell_size_m": 10.0},
           "weights": {"random": {"seed": 11}}, "objective": "pareto",
           "waypoints": {"spacing_m": 10.0}}
    big_document, big_request = planned(big)
    origin = paper_example()["origin"]
    zoned_document, zoned_request = planned(big | {
        "origin": origin, "zones": hundred_zones(), "margin_m": 2.0,
        "rally": [[origin["lat"] + 0.001 * k, origin["lon"] - 0.002 * k, 30.0]
                  for k in range(1, 6)],
        "fence": {"return_point": [origin["lat"] + 0.004, origin["lon"] - 0.004, 30.0]}})

    started = time.perf_counter()
    figures.render("grid", paper_document, paper_request, "png")
    print(f"first figure in this process (matplotlib's one-time start included): "
          f"{(time.perf_counter() - started) * 1e3:.0f} ms")

    bench_plan("paper 4 x 4", paper_document, paper_request, repeat=5)
    bench_plan("random 100 x 100", big_document, big_request, repeat=3)
    bench_plan("random 100 x 100, 100 zones", zoned_document, zoned_request, repeat=3)
    bench_zones(zoned_document, zoned_request, repeat=3)

    print("\nthe 100 x 100 grid's edges")
    ours = seconds(lambda: figures.render("grid", big_document, big_request, "png"), 3)
    naive = seconds(lambda: naive_grid(100, 100), 1)
    row("grid.png (image + collections)", ours, "one plot() per edge, no labels", naive)

    bench_route(big, repeat=3)
    grid = build_grid(PlanRequest.model_validate(big_request))
    edges = int(np.sum([~np.isnan(v[0]) for v in grid.edge_costs.values()]))
    print(f"\n(100 x 100 grid: {edges} edges, {len(big_document['pareto'])} Pareto paths, "
          f"{len(big_document['ties'])} tied paths, {len(big_document['waypoints'])} waypoints)")


if __name__ == "__main__":
    main()

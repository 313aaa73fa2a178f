"""Curves benchmark: curveplan's Bézier, arc-length sampling and piecewise curve, side by side
with named baselines measured in the same run.

    python bench/bench_curves.py            # about 20 s, most of it the de Casteljau baseline

1. Degree 2000, 1000 points, position + curvature: curveplan (log-space Bernstein, banded)
   vs the ``bezier`` package (de Casteljau, ``Curve.evaluate_multi`` on the curve and its two
   hodographs) vs the textbook ``comb(n, i) t^i (1 - t)^(n - i)`` (which overflows).
   Accuracy is measured against 60-digit mpmath at a few parameters.
2. 10,000 waypoints at equal arc length: curveplan vs a dense-table baseline
   (``scipy.integrate.cumulative_simpson`` over 100,001 samples, then ``np.interp``), with the
   arc-position error of each measured by ``scipy.integrate.quad``.
3. A 2000-node path: the piecewise curve (build, length, curvature summary, deviation, 10,000
   waypoints) vs the same work on the paper's single Bézier.
4. The 4 x 4 plan's curve work for a 7-node path (two tied candidates: curves, tie-break,
   the winner's report and waypoints) against the 1 ms budget.
5. Degree 1000 in space, 1000 points, curvature + torsion (issue 15: <= 100 ms, 1e-9 against
   mpmath): curveplan vs the same degree in the plane (curvature only) vs the ``bezier``
   package (de Casteljau on the curve's three hodographs).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import bezier
import mpmath
import numpy as np
from scipy import integrate
from scipy.special import comb

from planner.bezier import BezierCurve
from planner.curvature import (
    curvature_and_torsion,
    curvature_from_derivatives,
    summarize_curvature,
    torsion_from_derivatives,
)
from planner.curve import make_curve
from planner.tiebreak import rank_by_curvature

# The 60-digit torsion oracle is the test suite's (tests/planner/test_torsion.py): one reference,
# the one the tests hold the code to, measures the bench's accuracy too.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.planner.test_torsion import mp_curvature_and_torsion


def best_of(function: Callable[[], object], repeat: int) -> float:
    """Fastest of ``repeat`` runs, seconds: the figure least disturbed by a busy machine."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def once(function: Callable[[], object]) -> tuple[float, object]:
    start = time.perf_counter()
    result = function()
    return time.perf_counter() - start, result


def lattice_path(edges: int, seed: int, cell: float = 1.0) -> np.ndarray:
    moves = np.random.default_rng(seed).integers(0, 2, edges)
    rows = np.r_[0, np.cumsum(moves == 0)]
    cols = np.r_[0, np.cumsum(moves == 1)]
    return np.stack([-cols * cell, rows * cell], axis=1).astype(float)


def row(label: str, seconds: float, note: str = "") -> None:
    print(f"  {label:<44} {seconds * 1e3:>10.2f} ms  {note}")


def mp_position_and_curvature(points: np.ndarray, t: float) -> tuple[np.ndarray, float]:
    """60-digit reference: position and curvature from the Bernstein form and its derivatives."""
    with mpmath.workdps(60):
        n, tt = len(points) - 1, mpmath.mpf(t)

        def basis(degree: int) -> list[mpmath.mpf]:
            values, ratio = [(1 - tt) ** degree], tt / (1 - tt)
            for i in range(1, degree + 1):
                values.append(values[-1] * ratio * (degree - i + 1) / i)
            return values

        def combine(weights: list[mpmath.mpf], nodes: np.ndarray) -> np.ndarray:
            columns = ([mpmath.mpf(float(v)) for v in c] for c in nodes.T)
            return np.array([mpmath.fdot(weights, column) for column in columns])

        z = combine(basis(n), points)
        d1 = combine(basis(n - 1), n * np.diff(points, axis=0))
        d2 = combine(basis(n - 2), n * (n - 1) * np.diff(points, n=2, axis=0))
        kappa = (d1[0] * d2[1] - d1[1] * d2[0]) / mpmath.sqrt(d1[0] ** 2 + d1[1] ** 2) ** 3
        return np.array([float(v) for v in z]), float(kappa)


def high_degree() -> None:
    print("1. Degree 2000 Bezier, 1000 points, position + curvature")
    points = lattice_path(2000, seed=1)
    t = np.linspace(0.0, 1.0, 1000)
    curve = BezierCurve(points)

    def ours() -> tuple[np.ndarray, np.ndarray]:
        return curve.position_and_curvature(t)

    ours_s = best_of(ours, 5)
    position, kappa = ours()

    def package() -> tuple[np.ndarray, np.ndarray]:
        n = len(points) - 1
        nodes = np.asfortranarray(points.T)
        first = np.asfortranarray(n * np.diff(points, axis=0).T)
        second = np.asfortranarray(n * (n - 1) * np.diff(points, n=2, axis=0).T)
        z = bezier.Curve(nodes, degree=n).evaluate_multi(t).T
        d1 = bezier.Curve(first, degree=n - 1).evaluate_multi(t).T
        d2 = bezier.Curve(second, degree=n - 2).evaluate_multi(t).T
        return z, curvature_from_derivatives(d1, d2, 0.0)

    package_s, (package_position, package_kappa) = once(package)

    def naive() -> np.ndarray:
        n = len(points) - 1
        i = np.arange(n + 1)
        with np.errstate(all="ignore"):
            basis = comb(n, i) * t[:, None] ** i * (1.0 - t[:, None]) ** (n - i)
            return basis @ points

    naive_s = best_of(naive, 3)
    naive_position = naive()

    probes = [0.013, 0.31, 0.5, 0.77, 0.9991]
    size = float(np.ptp(points, axis=0).max())
    errors = {"curveplan": [0.0, 0.0], "bezier package": [0.0, 0.0]}
    for probe in probes:
        z, k = mp_position_and_curvature(points, probe)
        mine_z, mine_k = curve.evaluate(probe)[0], curve.curvature(probe)[0]
        errors["curveplan"][0] = max(errors["curveplan"][0], np.abs(mine_z - z).max() / size)
        errors["curveplan"][1] = max(errors["curveplan"][1], abs(mine_k - k) / abs(k))
    # The package at the same probes (one more de Casteljau evaluation of 5 points).
    n = len(points) - 1
    z_probe = bezier.Curve(np.asfortranarray(points.T), degree=n).evaluate_multi(
        np.array(probes)
    ).T
    for probe, zp in zip(probes, z_probe, strict=True):
        z, _ = mp_position_and_curvature(points, probe)
        errors["bezier package"][0] = max(errors["bezier package"][0], np.abs(zp - z).max() / size)
    agreement = np.abs(package_position - position).max() / size
    kappa_agreement = np.nanmax(np.abs(package_kappa - kappa) / np.maximum(np.abs(kappa), 1e-3))

    row("curveplan (log-space, banded)", ours_s,
        f"position err {errors['curveplan'][0]:.1e} of size, curvature err "
        f"{errors['curveplan'][1]:.1e} rel (vs mpmath)")
    row("bezier package (de Casteljau, run once)", package_s,
        f"position err {errors['bezier package'][0]:.1e}; agrees with curveplan to "
        f"{agreement:.1e} (position), {kappa_agreement:.1e} (curvature)")
    bad = np.count_nonzero(~np.isfinite(naive_position).all(axis=1))
    row("textbook comb(n, i) t^i (1 - t)^(n - i)", naive_s,
        f"{bad} of {len(t)} points NaN/inf (comb(2000, 1000) ~ 1e600 overflows)")
    print(f"  ratio: bezier package / curveplan = {package_s / ours_s:,.0f}x slower")


def waypoint_sampling() -> None:
    print("2. 10,000 waypoints at equal arc length")
    cases = {
        "paper's 7-node Bezier": make_curve(lattice_path(6, seed=2, cell=10.0), "bezier",
                                            cell_size_m=10.0),
        "piecewise, 2000-node path": make_curve(lattice_path(1999, seed=3), "piecewise",
                                                cell_size_m=1.0),
        "Bezier degree 2000": make_curve(lattice_path(2000, seed=4), "bezier", cell_size_m=1.0),
    }
    for name, curve in cases.items():
        assert curve.length > 0  # built once per plan, before sampling: time the sampling alone
        ours_s = best_of(lambda c=curve: c.sample(count=10_000), 5)
        waypoints = curve.sample(count=10_000)

        def dense_table(c=curve) -> np.ndarray:
            grid = np.linspace(0.0, 1.0, 100_001)
            speed = np.linalg.norm(c.derivatives(grid)[1], axis=1)
            s = integrate.cumulative_simpson(speed, x=grid, initial=0.0)
            return np.interp(np.linspace(0.0, s[-1], 10_000), s, grid)

        baseline_s = best_of(dense_table, 3)
        baseline_t = dense_table()
        spacing = waypoints.spacing_m

        def worst_error(ts: np.ndarray, c=curve, spacing: float = spacing) -> float:
            probes = np.linspace(1, len(ts) - 2, 4).astype(int)
            worst = 0.0
            for i in probes:
                lo, hi = ts[i - 1], ts[i]
                step = integrate.quad(
                    lambda x: float(np.linalg.norm(c.derivatives(x)[1][0])), lo, hi,
                    epsabs=0.0, epsrel=1e-12, limit=200,
                )[0]
                worst = max(worst, abs(step - spacing) / spacing)
            return worst

        print(f"  {name}:")
        row("    curveplan (Chebyshev pieces + Newton)", ours_s,
            f"interval error {worst_error(waypoints.t):.1e} of a spacing (quad)")
        row("    dense table (100,001 samples + interp)", baseline_s,
            f"interval error {worst_error(baseline_t):.1e} of a spacing; "
            f"ratio {baseline_s / ours_s:.1f}x")


def long_path() -> None:
    print("3. A 2000-node path: piecewise vs the single Bezier (build + length + summary +"
          " deviation + 10,000 waypoints)")
    nodes = lattice_path(1999, seed=5)
    results = {}
    for kind in ("piecewise", "bezier"):
        def work(kind: str = kind) -> tuple[float, float]:
            curve = make_curve(nodes, kind, cell_size_m=1.0)
            summarize_curvature(curve)
            deviation = curve.max_deviation(nodes)
            curve.sample(count=10_000)
            return curve.length, deviation

        seconds = best_of(work, 2)
        results[kind] = (seconds, *work())
    for kind, (seconds, length, deviation) in results.items():
        row(f"{kind}", seconds, f"length {length:.1f} m, max deviation {deviation:.3f} cells")
    print(f"  ratio: bezier / piecewise = {results['bezier'][0] / results['piecewise'][0]:.2f}x")


def small_plan() -> None:
    print("4. The 4 x 4 plan's curve work, 7-node path (2 tied candidates, tie-break, the"
          " winner's report, waypoints every 2 m)")
    cell = 10.0
    candidates = [lattice_path(6, seed=s, cell=cell) for s in (6, 7)]
    for kind in ("bezier", "piecewise"):
        def plan(kind: str = kind) -> None:
            result = rank_by_curvature(candidates, kind=kind, cell_size_m=cell)
            winner = result.reports[result.winner]
            winner.as_dict()
            result.as_dict()
            winner.curve.sample(spacing_m=2.0).as_dict()

        seconds = best_of(plan, 50)
        row(f"{kind}", seconds, f"vs the 1 ms budget: {seconds / 1e-3:.2f}x")


def space_path(edges: int, seed: int) -> np.ndarray:
    """A monotone 3-D lattice path (north, west, up one cell each), metres."""
    moves = np.random.default_rng(seed).integers(0, 3, edges)
    steps = np.eye(3)[moves] * [-1.0, 1.0, 1.0]
    return np.cumsum(np.vstack([np.zeros(3), steps]), axis=0)


def space_degree() -> None:
    print("5. Degree 1000 Bezier in space, 1000 points, curvature + torsion (budget 100 ms)")
    points = space_path(1000, seed=15)
    t = np.linspace(0.0, 1.0, 1000)
    curve = BezierCurve(points)
    curvature_and_torsion(curve, t[:2])  # the third hodograph, built once per curve
    ours_s = best_of(lambda: curvature_and_torsion(curve, t), 5)
    kappa, tau = curvature_and_torsion(curve, t)

    plane = BezierCurve(points[:, :2])
    plane_s = best_of(lambda: plane.curvature(t), 5)

    def package() -> tuple[np.ndarray, np.ndarray]:
        n = len(points) - 1
        hodographs = [
            bezier.Curve(np.asfortranarray(mpmath.ff(n, k) * np.diff(points, n=k, axis=0).T),
                         degree=n - k).evaluate_multi(t).T
            for k in (1, 2, 3)
        ]
        ones = np.ones(len(t))
        return (curvature_from_derivatives(*hodographs[:2], 0.0),
                torsion_from_derivatives(*hodographs, (ones, ones, ones), 0.0)[0])

    package_s, (package_kappa, package_tau) = once(package)

    probes = np.linspace(0, len(t) - 1, 12).astype(int)[1:-1]  # inner points: the ends are exact
    reference = np.array([mp_curvature_and_torsion(points, float(t[i])) for i in probes])
    kappa_error = np.max(np.abs(kappa[probes] - reference[:, 0]) / np.abs(reference[:, 0]))
    tau_error = np.max(np.abs(tau[probes] - reference[:, 1]) / np.abs(reference[:, 1]))
    package_tau_error = np.max(
        np.abs(package_tau[probes] - reference[:, 1]) / np.abs(reference[:, 1])
    )
    # Undefined where the path's first nodes line up (N N ...: no bend at t = 0).
    undefined = int(np.count_nonzero(np.isnan(tau)))
    bends = kappa > 0
    row("curveplan 3-D (curvature + torsion)", ours_s,
        f"vs mpmath at {len(probes)} points: curvature {kappa_error:.1e}, torsion {tau_error:.1e} "
        f"rel; {undefined} of {len(t)} torsions undefined; budget {ours_s / 0.1:.2f}x")
    row("curveplan 2-D, same degree (curvature)", plane_s, "the plane's figure, for scale")
    row("bezier package (de Casteljau, run once)", package_s,
        f"torsion err {package_tau_error:.1e} rel vs mpmath; curvature agrees to "
        f"{np.max(np.abs(package_kappa - kappa)[bends] / kappa[bends]):.1e}")
    print(f"  ratio: bezier package / curveplan = {package_s / ours_s:,.0f}x slower;"
          f" 3-D / 2-D = {ours_s / plane_s:.2f}x")


if __name__ == "__main__":
    high_degree()
    waypoint_sampling()
    long_path()
    small_plan()
    space_degree()

"""The top of the curve modules: the factory builds every kind, refuses what it cannot build
naming the field, and both kinds satisfy the one Curve protocol."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from planner.bezier import BezierCurve
from planner.curve import CURVE_KINDS, Curve, make_curve
from planner.errors import CurveError, PlannerError
from planner.smoothing import PiecewiseCurve

from .conftest import nodes_of

PATH = nodes_of("NNWWNW")
TYPES = {"bezier": BezierCurve, "piecewise": PiecewiseCurve}


class TestFactory:
    @pytest.mark.parametrize("kind", CURVE_KINDS)
    def test_every_kind_is_built_and_is_a_curve(self, kind: str) -> None:
        curve = make_curve(PATH, kind, cell_size_m=1.0)
        assert type(curve) is TYPES[kind]
        assert curve.kind == kind
        assert isinstance(curve, Curve)

    def test_the_kinds_are_the_ones_the_factory_knows(self) -> None:
        assert set(CURVE_KINDS) == set(TYPES)

    def test_bezier_is_the_default_with_every_node_a_control_point(self) -> None:
        curve = make_curve(PATH, cell_size_m=1.0)
        assert isinstance(curve, BezierCurve)
        np.testing.assert_array_equal(curve.control_points, PATH)

    @pytest.mark.parametrize("kind", CURVE_KINDS)
    def test_both_kinds_meet_the_path_at_its_ends(self, kind: str) -> None:
        curve = make_curve(PATH, kind, cell_size_m=2.0)
        np.testing.assert_array_equal(curve.evaluate([0.0, 1.0]), PATH[[0, -1]])

    @pytest.mark.parametrize(
        ("kind", "cell", "message"),
        [
            ("spline", 1.0, "curve.kind: unknown kind 'spline'; expected one of "
                            "('bezier', 'piecewise')"),
            ("Bezier", 1.0, "curve.kind: unknown kind 'Bezier'; expected one of "
                            "('bezier', 'piecewise')"),
            ("bezier", 0.0, "grid.cell_size_m: must be a positive finite number, got 0.0"),
            ("bezier", -1, "grid.cell_size_m: must be a positive finite number, got -1.0"),
            ("piecewise", float("inf"), "grid.cell_size_m: must be a positive finite number, "
                                        "got inf"),
            ("piecewise", True, "grid.cell_size_m: expected a number, got True"),
            ("piecewise", "1", "grid.cell_size_m: expected a number, got '1'"),
            # The cell size is checked first, for every kind, the one that ignores it too.
            ("spline", None, "grid.cell_size_m: expected a number, got None"),
        ],
    )
    def test_what_it_cannot_build_is_refused_naming_the_field(
        self, kind: str, cell: object, message: str
    ) -> None:
        with pytest.raises(CurveError) as info:
            make_curve(PATH, kind, cell_size_m=cell)
        assert str(info.value) == message
        assert f"{info.value.field}: {info.value.reason}" == message

    def test_bad_nodes_are_refused_by_the_kind_that_reads_them(self) -> None:
        with pytest.raises(CurveError, match=r"^curve\.control_points: expected an array"):
            make_curve([1.0, 2.0], "bezier", cell_size_m=1.0)
        with pytest.raises(CurveError, match=r"^path\.nodes: expected an array"):
            make_curve([1.0, 2.0], "piecewise", cell_size_m=1.0)

    def test_the_callers_nodes_are_neither_changed_nor_shared(self) -> None:
        nodes = PATH.copy()
        curve = make_curve(nodes, "bezier", cell_size_m=1.0)
        nodes[0] = 99.0
        np.testing.assert_array_equal(curve.control_points[0], PATH[0])
        assert not curve.control_points.flags.writeable


class TestCurveError:
    def test_is_a_planner_error_and_a_value_error_with_field_and_reason(self) -> None:
        error = CurveError("waypoints.count", "must be an integer >= 2, got 1")
        assert isinstance(error, PlannerError)
        assert isinstance(error, ValueError)
        assert (error.field, error.reason) == ("waypoints.count", "must be an integer >= 2, got 1")

    def test_survives_a_trip_between_processes_with_its_attributes(self) -> None:
        # The service re-raises errors of its worker processes, which arrive pickled.
        with pytest.raises(CurveError) as info:
            make_curve(PATH, "spline", cell_size_m=1.0)
        copy = pickle.loads(pickle.dumps(info.value))
        assert type(copy) is CurveError
        assert (str(copy), copy.field, copy.reason) == (
            str(info.value), info.value.field, info.value.reason
        )


class TestProtocol:
    def test_an_object_without_the_curve_methods_is_no_curve(self) -> None:
        assert not isinstance(PATH, Curve)

    @pytest.mark.parametrize("kind", CURVE_KINDS)
    def test_every_protocol_member_answers_in_its_documented_shape(self, kind: str) -> None:
        curve = make_curve(PATH, kind, cell_size_m=1.0)
        t = np.linspace(0.0, 1.0, 5)
        assert curve.dimension == 2
        assert curve.breakpoints[[0, -1]].tolist() == [0.0, 1.0]
        assert np.all(np.diff(curve.breakpoints) > 0)
        assert curve.evaluate(t).shape == (5, 2)
        assert [a.shape for a in curve.derivatives(t)] == [(5, 2)] * 3
        assert curve.curvature(t).shape == (5,)
        position, kappa = curve.position_and_curvature(t)
        np.testing.assert_array_equal(position, curve.evaluate(t))
        np.testing.assert_array_equal(kappa, curve.curvature(t))
        assert [b.shape for b in curve.derivative_bounds(t)] == [(5,), (5,)]
        assert curve.analysis is curve.analysis  # computed once and kept
        assert curve.length == curve.arc_length_table.length > 0
        assert len(curve.sample(count=4)) == 4
        assert curve.max_deviation(PATH) >= 0.0

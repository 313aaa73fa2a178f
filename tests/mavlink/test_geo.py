"""Geo-referencing: local grid metres <-> WGS84, checked against an independent geodesic oracle
(pymap3d's Vincenty solution of the inverse geodesic problem, which shares no code with the
ENU/ECEF path under test) and by round trips over the whole globe."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymap3d.vincenty import vdist

from mavlink.errors import InvalidMission
from mavlink.mission.geo import GeoError, Origin, enu_to_geodetic, geodetic_to_enu, rotate_en

ROUND_TRIP_TOLERANCE_M = 0.01  # the spec: a mission of 50 km comes back within 1 cm
WGS84_A, WGS84_F = 6_378_137.0, 1 / 298.257223563


def metres_per_degree_of_latitude(lat_deg: float) -> float:
    """The meridian radius of curvature M = a (1 - e^2) / (1 - e^2 sin^2 lat)^(3/2), per degree:
    111,131.8 m at 45 degrees (the "111,132 m" of the textbooks)."""
    e2 = WGS84_F * (2 - WGS84_F)
    meridian = WGS84_A * (1 - e2) / (1 - e2 * math.sin(math.radians(lat_deg)) ** 2) ** 1.5
    return meridian * math.pi / 180


MISSION_HALF_WIDTH_M = 50_000.0

origins = st.builds(
    Origin,
    lat=st.one_of(
        st.sampled_from([-90.0, -89.9999, -80.0, 0.0, 66.5, 89.9, 89.9999, 90.0]),
        st.floats(-90, 90),
    ),
    lon=st.one_of(st.sampled_from([-180.0, 0.0, 179.9999, 180.0]), st.floats(-180, 180)),
    alt_m=st.floats(-500, 9_000),
)
rotations = st.one_of(st.sampled_from([0.0, 90.0, -90.0, 180.0, 360.0]), st.floats(-720, 720))


def local_points(columns: int) -> st.SearchStrategy[np.ndarray]:
    horizontal = st.floats(-MISSION_HALF_WIDTH_M, MISSION_HALF_WIDTH_M)
    up = st.floats(-500, 10_000)
    return st.integers(1, 20).flatmap(
        lambda n: arrays(
            np.float64,
            (n, columns),
            elements=horizontal if columns == 2 else st.one_of(horizontal, up),
        )
    )


def geodesic(origin: Origin, lat: float, lon: float) -> tuple[float, float]:
    """Distance (m) and initial azimuth (degrees clockwise from north) from the origin."""
    distance, azimuth = vdist(origin.lat, origin.lon, lat, lon)
    return float(distance), float(azimuth)


class TestOrigin:
    @pytest.mark.parametrize("lat", [-90.0, 0.0, 90.0])
    @pytest.mark.parametrize("lon", [-180.0, 0.0, 180.0])
    def test_accepts_the_closed_ranges(self, lat: float, lon: float) -> None:
        # Exact: an Origin stores the numbers it is given, unchanged.
        assert Origin(lat, lon, 0.0) == Origin(lat=lat, lon=lon, alt_m=0.0)

    @pytest.mark.parametrize(
        ("lat", "lon", "alt_m", "message"),
        [
            (90.5, 0.0, 0.0, "origin.lat: latitude 90.5 is outside [-90, 90]"),
            (-91.0, 0.0, 0.0, "origin.lat: latitude -91.0 is outside [-90, 90]"),
            (math.nan, 0.0, 0.0, "origin.lat: must be a finite number, got nan"),
            ("47", 0.0, 0.0, "origin.lat: expected a number, got '47'"),
            (True, 0.0, 0.0, "origin.lat: expected a number, got True"),
            (0.0, 180.25, 0.0, "origin.lon: longitude 180.25 is outside [-180, 180]"),
            (0.0, -math.inf, 0.0, "origin.lon: must be a finite number, got -inf"),
            (0.0, 0.0, math.nan, "origin.alt_m: must be a finite number, got nan"),
            (0.0, 0.0, math.inf, "origin.alt_m: must be a finite number, got inf"),
            (0.0, 0.0, None, "origin.alt_m: expected a number, got None"),
            (0.0, 0.0, 1e39, "origin.alt_m: altitude 1e+39 m is outside [-500, 10000] m"),
            (0.0, 0.0, -501.0, "origin.alt_m: altitude -501.0 m is outside [-500, 10000] m"),
        ],
    )
    def test_rejects_bad_fields_by_name(
        self, lat: object, lon: object, alt_m: object, message: str
    ) -> None:
        with pytest.raises(GeoError) as caught:
            Origin(lat, lon, alt_m)  # type: ignore[arg-type]
        assert str(caught.value) == message
        assert caught.value.field == message.split(":")[0]
        assert isinstance(caught.value, ValueError)
        assert isinstance(caught.value, InvalidMission)

    def test_stores_plain_floats(self) -> None:
        origin = Origin(np.float32(45.5), 10, np.int64(3))  # type: ignore[arg-type]
        assert [type(v) for v in (origin.lat, origin.lon, origin.alt_m)] == [float] * 3


class TestKnownAnswers:
    def test_a_point_100_m_north_is_100_over_111132_degrees_of_latitude_further(self) -> None:
        origin = Origin(45.0, 10.0, 0.0)
        lat, lon = enu_to_geodetic([[0.0, 100.0]], origin)[0]
        assert metres_per_degree_of_latitude(45.0) == pytest.approx(111_132, abs=1)
        assert lat - 45.0 == pytest.approx(100.0 / metres_per_degree_of_latitude(45.0), rel=1e-6)
        assert lon == pytest.approx(10.0, abs=1e-12)
        distance, azimuth = geodesic(origin, lat, lon)
        assert distance == pytest.approx(100.0, abs=1e-6)
        assert azimuth == pytest.approx(0.0, abs=1e-6)

    def test_a_point_east_on_the_equator_is_on_the_equator(self) -> None:
        lat, lon = enu_to_geodetic([[1_000.0, 0.0]], Origin(0.0, 0.0, 0.0))[0]
        assert lat == pytest.approx(0.0, abs=1e-12)
        assert lon * math.pi / 180 * 6_378_137.0 == pytest.approx(1_000.0, abs=1e-3)

    def test_rotating_by_90_turns_grid_east_into_true_north(self) -> None:
        origin = Origin(47.4, 8.5, 400.0)
        turned = enu_to_geodetic([[100.0, 0.0]], origin, rotation_deg=90.0)
        north = enu_to_geodetic([[0.0, 100.0]], origin)
        np.testing.assert_allclose(turned, north, rtol=0, atol=1e-12)
        _, azimuth = geodesic(origin, *turned[0])
        assert azimuth == pytest.approx(0.0, abs=1e-6)

    def test_grid_north_turned_counter_clockwise_points_west(self) -> None:
        origin = Origin(-33.9, 151.2, 20.0)
        lat, lon = enu_to_geodetic([[0.0, 100.0]], origin, rotation_deg=90.0)[0]
        _, azimuth = geodesic(origin, lat, lon)
        assert azimuth == pytest.approx(270.0, abs=1e-6)

    def test_longitudes_wrap_across_the_antimeridian(self) -> None:
        lat, lon = enu_to_geodetic([[1_000.0, 0.0]], Origin(10.0, 179.999, 0.0))[0]
        assert -180.0 < lon < -179.99
        assert geodesic(Origin(10.0, 179.999, 0.0), lat, lon)[0] == pytest.approx(1_000.0, abs=1e-3)

    def test_height_is_in_the_origins_datum(self) -> None:
        ((lat, lon, alt),) = enu_to_geodetic([[0.0, 0.0, 25.0]], Origin(47.0, 8.0, 488.0))
        assert (lat, lon, alt) == pytest.approx((47.0, 8.0, 513.0), abs=1e-9)

    def test_a_flat_pair_has_the_same_map_position_as_the_point_at_zero_up(self) -> None:
        origin = Origin(60.0, 25.0, 10.0)
        flat = enu_to_geodetic([[30_000.0, -20_000.0]], origin)
        raised = enu_to_geodetic([[30_000.0, -20_000.0, 0.0]], origin)
        # Exact: a pair is documented as the point at up = 0, and it is the identical computation
        # (the same pymap3d call with an up column of zeros), so the same bits come out.
        np.testing.assert_array_equal(flat[0], raised[0, :2])

    def test_empty_arrays_give_empty_arrays(self) -> None:
        assert enu_to_geodetic(np.empty((0, 2)), Origin(0, 0, 0)).shape == (0, 2)
        assert geodetic_to_enu(np.empty((0, 3)), Origin(0, 0, 0)).shape == (0, 3)


class TestAgainstTheGeodesicOracle:
    @settings(derandomize=True, deadline=None, max_examples=150)
    @given(
        lat=st.floats(-89.5, 89.5),
        lon=st.floats(-180, 180),
        distance=st.floats(1.0, 2_000.0),
        bearing_ccw_from_east=st.floats(0, 360, exclude_max=True),
        rotation=rotations,
    )
    def test_distance_and_azimuth_match_vincenty(
        self, lat: float, lon: float, distance: float, bearing_ccw_from_east: float, rotation: float
    ) -> None:
        origin = Origin(lat, lon, 0.0)
        angle = math.radians(bearing_ccw_from_east)
        grid = [[distance * math.cos(angle), distance * math.sin(angle)]]
        got_distance, got_azimuth = geodesic(
            origin, *enu_to_geodetic(grid, origin, rotation_deg=rotation)[0]
        )
        # A tangent-plane chord of 2 km is shorter than its geodesic by d^3 / (3 R^2) < 0.1 mm.
        assert got_distance == pytest.approx(distance, abs=1e-4)
        expected_azimuth = (90.0 - bearing_ccw_from_east - rotation) % 360.0
        gap = (got_azimuth - expected_azimuth + 180.0) % 360.0 - 180.0
        assert abs(gap) < 1e-5  # degrees: 0.2 mm at 2 km


class TestRoundTrips:
    @settings(derandomize=True, deadline=None, max_examples=400)
    @given(
        origin=origins,
        rotation=rotations,
        points=st.sampled_from([2, 3]).flatmap(local_points),
    )
    def test_points_with_or_without_height_come_back_within_a_centimetre(
        self, origin: Origin, rotation: float, points: np.ndarray
    ) -> None:
        geodetic = enu_to_geodetic(points, origin, rotation_deg=rotation)
        assert np.all(np.abs(geodetic[:, 0]) <= 90.0)
        assert np.all((geodetic[:, 1] > -180.0) & (geodetic[:, 1] <= 180.0))
        back = geodetic_to_enu(geodetic, origin, rotation_deg=rotation)
        assert np.max(np.linalg.norm(back - points, axis=1)) < ROUND_TRIP_TOLERANCE_M

    @settings(derandomize=True, deadline=None, max_examples=100)
    @given(points=local_points(2), rotation=rotations)
    def test_rotation_is_undone_by_its_opposite(self, points: np.ndarray, rotation: float) -> None:
        back = rotate_en(rotate_en(points, rotation), -rotation)
        np.testing.assert_allclose(back, points, rtol=0, atol=1e-6)
        np.testing.assert_allclose(
            np.hypot(*rotate_en(points, rotation).T), np.hypot(*points.T), rtol=1e-12, atol=1e-9
        )


class TestInputs:
    def test_the_callers_array_is_not_modified(self) -> None:
        points = np.array([[10.0, 20.0, 5.0], [-3.0, 4.0, 0.0]])
        points.flags.writeable = False  # any write would raise
        copy = points.copy()
        geodetic = enu_to_geodetic(points, Origin(1.0, 2.0, 3.0), rotation_deg=30.0)
        geodetic_before = geodetic.copy()
        geodetic_to_enu(geodetic, Origin(1.0, 2.0, 3.0), rotation_deg=30.0)
        # Exact: nothing may write to a caller's array, not even in the last bit.
        np.testing.assert_array_equal(points, copy)
        np.testing.assert_array_equal(geodetic, geodetic_before)

    @pytest.mark.parametrize(
        ("points", "message"),
        [
            ([1.0, 2.0], "points_enu: expected an array of shape (n, 2) or (n, 3), got (2,)"),
            (
                [[1.0, 2.0, 3.0, 4.0]],
                "points_enu: expected an array of shape (n, 2) or (n, 3), got (1, 4)",
            ),
            (
                [[0.0, 0.0], [math.nan, 1.0]],
                "points_enu[1]: coordinates must be finite, got [nan, 1.0]",
            ),
            ([[0.0, math.inf]], "points_enu[0]: coordinates must be finite, got [0.0, inf]"),
        ],
    )
    def test_bad_point_arrays_are_named(self, points: object, message: str) -> None:
        with pytest.raises(GeoError, match=None) as caught:
            enu_to_geodetic(points, Origin(0, 0, 0))  # type: ignore[arg-type]
        assert str(caught.value) == message

    def test_text_is_not_a_point_array(self) -> None:
        with pytest.raises(GeoError, match=r"^points_enu: expected an array of numbers"):
            enu_to_geodetic([["a", "b"]], Origin(0, 0, 0))  # type: ignore[list-item]

    @pytest.mark.parametrize(
        ("rotation", "message"),
        [
            (math.nan, "rotation_deg: must be a finite number, got nan"),
            (math.inf, "rotation_deg: must be a finite number, got inf"),
            ("90", "rotation_deg: expected a number, got '90'"),
        ],
    )
    def test_bad_rotations_are_named(self, rotation: object, message: str) -> None:
        for convert, points in ((enu_to_geodetic, [[1.0, 1.0]]), (geodetic_to_enu, [[1.0, 1.0]])):
            with pytest.raises(GeoError) as caught:
                convert(points, Origin(0, 0, 0), rotation_deg=rotation)  # type: ignore[arg-type]
            assert str(caught.value) == message

    def test_latitudes_beyond_the_poles_are_refused(self) -> None:
        with pytest.raises(GeoError) as caught:
            geodetic_to_enu([[0.0, 0.0], [90.5, 0.0]], Origin(0, 0, 0))
        assert str(caught.value) == "points_geodetic[1]: latitude 90.5 is outside [-90, 90]"

"""Box corners and 2-D convex hulls (dhm.geometry)."""

import math

import numpy as np
import pytest

from dhm.geometry import (
    box_corners,
    box_distance,
    box_signed_distance,
    convex_hull_ccw,
    rpy_matrix,
)


def _signed_area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def test_an_axis_aligned_box_has_its_corners_at_centre_plus_minus_half_sizes():
    corners = box_corners((1.0, 2.0, 3.0), (0.4, 0.2, 0.1))
    assert corners.shape == (8, 3)
    np.testing.assert_allclose(corners.min(axis=0), [0.8, 1.9, 2.95], atol=1e-15)
    np.testing.assert_allclose(corners.max(axis=0), [1.2, 2.1, 3.05], atol=1e-15)
    np.testing.assert_allclose(corners.mean(axis=0), [1.0, 2.0, 3.0], atol=1e-15)


def test_a_yawed_box_swaps_its_footprint_and_keeps_its_edges():
    # 90 deg of yaw turns the 0.4 m x-side along y (URDF rpy, R = Rz Ry Rx).
    corners = box_corners((0.0, 0.0, 0.0), (0.4, 0.2, 0.1), (0.0, 0.0, 90.0))
    np.testing.assert_allclose(corners.max(axis=0), [0.1, 0.2, 0.05], atol=1e-12)
    edges = {round(float(np.linalg.norm(a - b)), 9) for a in corners for b in corners}
    assert {0.4, 0.2, 0.1} <= edges
    # Roll 90 deg maps the box's y axis onto z.
    rolled = box_corners((0.0, 0.0, 0.0), (0.4, 0.2, 0.1), (90.0, 0.0, 0.0))
    np.testing.assert_allclose(rolled.max(axis=0), [0.2, 0.05, 0.1], atol=1e-12)


def test_rpy_matrix_is_yaw_pitch_roll_composed():
    r, p, y = 0.3, -0.5, 1.1
    rz = rpy_matrix((0.0, 0.0, y))
    ry = rpy_matrix((0.0, p, 0.0))
    rx = rpy_matrix((r, 0.0, 0.0))
    np.testing.assert_allclose(rpy_matrix((r, p, y)), rz @ ry @ rx, atol=1e-15)
    m = rpy_matrix((r, p, y))
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(m) == pytest.approx(1.0)
    assert rz[1, 0] == pytest.approx(math.sin(y))  # +x turns toward +y


def test_the_hull_of_a_square_with_inner_and_edge_points_is_its_corners_ccw():
    square = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]
    inner = [(1.0, 0.5), (0.3, 0.9), (1.0, 0.0), (2.0, 0.5), (0.0, 0.0)]  # edge and repeated
    hull = convex_hull_ccw(np.array(inner + square))
    assert len(hull) == 4
    assert {tuple(p) for p in hull} == set(square)
    assert _signed_area(hull) == pytest.approx(2.0)  # positive: counter-clockwise
    np.testing.assert_array_equal(hull[0], [0.0, 0.0])  # starts at the lowest x, then y


def test_the_hull_of_random_points_contains_them_all():
    pts = np.random.default_rng(7).normal(size=(200, 2))
    hull = convex_hull_ccw(pts)
    assert _signed_area(hull) > 0.0
    edges = np.roll(hull, -1, axis=0) - hull
    for p in pts:  # every point on the left of (or on) every edge
        cross = edges[:, 0] * (p[1] - hull[:, 1]) - edges[:, 1] * (p[0] - hull[:, 0])
        assert cross.min() >= -1e-12
    assert convex_hull_ccw(np.array([[1.0, 1.0], [0.0, 0.0]])).tolist() == [[0.0, 0.0],
                                                                            [1.0, 1.0]]


def test_box_signed_distance_outside_at_a_face_an_edge_and_a_corner_and_inside():
    rot = rpy_matrix(np.radians([0.0, 0.0, 90.0]))  # box x along world y
    half = np.array([0.2, 0.1, 0.05])
    centre = np.array([1.0, 0.0, 0.5])
    pts = np.array([[1.0, 0.0, 0.65],     # 0.10 above the top face
                    [1.3, 0.0, 0.65],     # beyond the top and the world-x side (half 0.1)
                    [1.3, 0.5, 0.65],     # beyond a corner
                    [1.0, 0.0, 0.52]])    # inside, 0.03 below the top
    d, n = box_signed_distance(pts, centre, rot, half)
    assert d == pytest.approx([0.10, math.hypot(0.2, 0.1), math.sqrt(0.2**2 + 0.3**2 + 0.1**2),
                               -0.03])
    assert n[0] == pytest.approx([0.0, 0.0, 1.0])
    assert n[3] == pytest.approx([0.0, 0.0, 1.0])
    assert np.linalg.norm(n, axis=1) == pytest.approx(np.ones(4))


def test_box_signed_distance_gradient_matches_finite_differences():
    rng = np.random.default_rng(3)
    rot = rpy_matrix(rng.uniform(-1.0, 1.0, 3))
    half, centre = np.array([0.3, 0.2, 0.1]), np.array([0.1, -0.2, 0.4])
    pts = centre + rng.uniform(-0.6, 0.6, (200, 3))
    d, n = box_signed_distance(pts, centre, rot, half)
    h = 1e-6
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = h
        fd = (box_signed_distance(pts + step, centre, rot, half)[0]
              - box_signed_distance(pts - step, centre, rot, half)[0]) / (2 * h)
        assert np.allclose(fd, n[:, axis], atol=1e-5)
    assert np.any(d < 0.0) and np.any(d > 0.0)


def test_box_distance_is_box_signed_distance_without_the_gradient():
    # The clearance's violation check reads distances only; they must be the same numbers,
    # bit for bit, inside and outside the box (the posture solves stay the same).
    rng = np.random.default_rng(7)
    rotation = rpy_matrix(np.radians([10.0, -20.0, 35.0]))
    points = rng.uniform(-0.6, 0.6, size=(500, 3))
    center, half = [0.05, -0.02, 0.1], [0.2, 0.1, 0.3]
    d, _ = box_signed_distance(points, center, rotation, half)
    assert np.any(d < 0.0) and np.any(d > 0.0)
    np.testing.assert_array_equal(box_distance(points, center, rotation, half), d)

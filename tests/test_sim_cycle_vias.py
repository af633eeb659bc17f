"""Via-points over the table's edge: the candidates' search and its collision check."""

from __future__ import annotations

import numpy as np

from dhm.sim.cycle_paths import path_clears, reach_vias, via_candidates
from dhm.sim.cycle_spec import BoxSpec

TABLE = BoxSpec("table", (0.40, 0.0, 0.84), (0.40, 0.80, 0.04), (0.0, 0.0, 0.0))
DOWN, FORWARD = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
PINCH = np.array([1.0, 0.0, -1.0]) / np.sqrt(2.0)  # fingers pitched 45 deg down, as at a pick


def test_via_candidates_are_lowest_lifts_in_order_and_reach_vias_the_shortest():
    rest, above = np.array([0.08, -0.18, 0.74]), np.array([0.25, -0.26, 1.03])
    candidates = via_candidates(rest, above, (TABLE,), (DOWN, PINCH), 0.14)
    assert candidates and len(candidates) >= 2
    # Each one is the lowest passing lift of its fraction: 1 cm lower fails.
    for v in candidates:
        lower = v - [0.0, 0.0, 0.01]
        assert path_clears([rest, v, above], [DOWN, _turned(rest, v, above), PINCH], 0.14,
                           (TABLE,))
        assert not path_clears([rest, lower, above], [DOWN, _turned(rest, lower, above),
                                                      PINCH], 0.14, (TABLE,))
    assert [float(v[0]) for v in candidates] == sorted(float(v[0]) for v in candidates)
    shortest = min(candidates, key=lambda v: np.linalg.norm(v - rest)
                   + np.linalg.norm(above - v))
    np.testing.assert_array_equal(reach_vias(rest, above, (TABLE,), (DOWN, PINCH), 0.14)[0],
                                  shortest)


def _turned(a: np.ndarray, via: np.ndarray, b: np.ndarray) -> np.ndarray:
    first, second = np.linalg.norm(via - a), np.linalg.norm(b - via)
    return (second * DOWN + first * PINCH) / (first + second)


def test_a_clear_straight_reach_needs_no_via_point():
    over = (np.array([0.30, -0.2, 1.0]), np.array([0.50, -0.2, 1.0]))
    assert via_candidates(*over, (TABLE,), (FORWARD, FORWARD), 0.14) == []

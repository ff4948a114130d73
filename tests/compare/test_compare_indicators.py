"""Indicators against hand calculations; the normalisation policy; traces."""

from __future__ import annotations

import numpy as np
import pytest

from tvaopt.compare import (
    build_space,
    hypervolume,
    igd_plus,
    indicator_trace,
    on_grid,
    reference_front,
)
from tvaopt.errors import InputError

STAIRS = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])


def test_hypervolume_by_hand():
    # ref (4, 4): columns x in [1,2], [2,3], [3,4] have heights 1, 2, 3
    assert hypervolume(STAIRS, [4.0, 4.0]) == pytest.approx(6.0)
    # a dominated and a duplicated point change nothing
    assert hypervolume(np.vstack([STAIRS, [[2.5, 2.5], [2.0, 2.0]]]), [4, 4]) == pytest.approx(6)
    # points that do not dominate the reference point add nothing
    assert hypervolume(np.vstack([STAIRS, [[0.5, 5.0]]]), [4.0, 4.0]) == pytest.approx(6.0)
    assert hypervolume(np.array([[0.0, 0.0, 0.0]]), [1.0, 2.0, 3.0]) == pytest.approx(6.0)
    assert hypervolume(np.empty((0, 2)), [4.0, 4.0]) == 0.0


def test_igd_plus_by_hand():
    ref = np.array([[0.0, 1.0], [1.0, 0.0]])
    # d+((0.5, 1), (0, 1)) = 0.5 and d+((0.5, 1), (1, 0)) = sqrt(0 + 1) = 1
    assert igd_plus(np.array([[0.5, 1.0]]), ref) == pytest.approx(0.75)
    assert igd_plus(ref, ref) == 0.0
    assert igd_plus(np.array([[-1.0, -1.0]]), ref) == 0.0  # dominating the reference: 0
    assert igd_plus(np.empty((0, 2)), ref) == np.inf


def test_reference_front_is_the_nondominated_union():
    R = reference_front([STAIRS, np.array([[1.5, 1.5], [4.0, 0.5]]), np.empty((0, 2))])
    assert sorted(map(tuple, R)) == [(1.0, 3.0), (1.5, 1.5), (3.0, 1.0), (4.0, 0.5)]
    with pytest.raises(InputError, match="fronts"):
        reference_front([np.empty((0, 2))])
    with pytest.raises(InputError, match="fronts"):
        reference_front([STAIRS, np.zeros((1, 3))])


def test_space_from_union_with_margin():
    runs = [STAIRS[:2], STAIRS[1:]]
    space = build_space(runs)
    np.testing.assert_allclose(space.ideal, [1.0, 1.0])
    np.testing.assert_allclose(space.nadir, [3.0, 3.0])
    np.testing.assert_allclose(space.ref_point, [1.1, 1.1])
    np.testing.assert_allclose(space.normalise(STAIRS), [[0, 1], [0.5, 0.5], [1, 0]])
    # normalised stairs against (1.1, 1.1): columns of width 0.5, 0.5, 0.1 and heights
    # 0.1, 0.6, 1.1
    assert space.hypervolume(STAIRS) == pytest.approx(0.5 * 0.1 + 0.5 * 0.6 + 0.1 * 1.1)
    assert space.igd_plus(space.reference_front) == 0.0
    assert space.igd_plus(STAIRS[:1]) > 0.0
    d = space.to_dict()
    assert d["ref_point"] == pytest.approx([3.2, 3.2]) and d["reference_front_size"] == 3


def test_space_with_user_reference_point_and_given_front():
    space = build_space([STAIRS[:1]], ref_point=[4.0, 4.0], reference=STAIRS)
    assert space.policy == "user"
    # HV in normalised units = HV in objective units / (span_1 * span_2) = 6 / 4
    assert space.hypervolume(STAIRS) == pytest.approx(6.0 / 4.0)
    with pytest.raises(InputError, match="ref_point"):
        build_space([STAIRS], ref_point=[4.0])
    with pytest.raises(InputError, match="margin"):
        build_space([STAIRS], margin=-0.1)


def test_degenerate_range_is_not_divided_by_zero():
    space = build_space([np.array([[1.0, 2.0]])])
    np.testing.assert_allclose(space.span, [1.0, 1.0])
    assert space.hypervolume(np.array([[1.0, 2.0]])) == pytest.approx(1.1 * 1.1)


def test_trace_and_step_interpolation():
    space = build_space([STAIRS])
    history = [(10, STAIRS[:1]), (20, STAIRS[:2]), (30, STAIRS)]
    n, hv = indicator_trace(history, space, "hv")
    assert list(n) == [10, 20, 30] and np.all(np.diff(hv) > 0)
    _, igd = indicator_trace(history, space, "igd_plus")
    assert igd[-1] == 0.0 and np.all(np.diff(igd) < 0)
    grid = on_grid(n, hv, [5, 10, 15, 30, 40])
    assert np.isnan(grid[0])
    np.testing.assert_array_equal(grid[1:], [hv[0], hv[0], hv[2], hv[2]])
    with pytest.raises(InputError, match="indicator"):
        indicator_trace(history, space, "igd")

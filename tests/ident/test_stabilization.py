"""Stabilization diagram and automatic mode selection on poles whose history is known."""

import numpy as np
import pytest

from ident.frf import f_zeta_to_poles
from ident.rfp import hessenberg_eigvals
from ident.stabilization import (Diagram, classify_poles, select_mode_arrays, select_modes,
                                 stabilization_diagram)

F_TRUE = np.array([205.0, 400.0, 754.5])
ZETA_TRUE = np.array([0.014, 0.012, 0.008])
SHAPES = np.array([[1.0, 0.5, -0.2, 0.1], [0.0, 1.0, 0.3, -0.7], [0.4, -0.4, 1.0, 0.2]])


def _history(n_orders=12, seed=0):
    """Orders 2, 4, ...: the three modes with a tiny scatter from the first order on, and one
    spurious pole an order that lands somewhere new each time with a random vector."""
    rng = np.random.default_rng(seed)
    per_order = []
    for i in range(n_orders):
        f = F_TRUE * (1 + 1e-5 * rng.standard_normal(3))
        z = ZETA_TRUE * (1 + 1e-3 * rng.standard_normal(3))
        shapes = SHAPES + 1e-4 * rng.standard_normal(SHAPES.shape)
        f_sp = rng.uniform(250, 1000)
        poles = np.concatenate([f_zeta_to_poles(f, z), f_zeta_to_poles([f_sp], [0.05])])
        shapes = np.vstack([shapes, rng.standard_normal((1, 4))])
        order = np.argsort(poles.imag)
        per_order.append((2 * (i + 1), poles[order], shapes[order]))
    return per_order


def test_stable_modes_are_found_and_the_wanderer_is_not():
    per_order = _history()
    d = classify_poles(per_order)
    status = d.status
    true_rows = np.any(np.abs(d.f_hz[:, None] / F_TRUE[None, :] - 1) < 1e-3, axis=1)
    # the first order has nothing to compare with; after it every true pole is stable
    first = d.order == 2
    assert set(status[first]) == {"new"}, status[first]
    assert set(status[true_rows & ~first]) == {"s"}, status[true_rows & ~first]
    assert not np.any(status[~true_rows] == "s"), status[~true_rows]
    modes = select_mode_arrays(d)
    np.testing.assert_allclose(modes["f_hz"], F_TRUE, rtol=1e-4)
    np.testing.assert_allclose(modes["zeta"], ZETA_TRUE, rtol=5e-3)
    # one pole an order from the second order on, the estimate from the highest order
    assert list(modes["n_stable"]) == [11, 11, 11], modes["n_stable"]
    assert list(modes["first_order"]) == [4, 4, 4], modes["first_order"]
    np.testing.assert_array_equal(d.order[modes["row"]], [24, 24, 24])
    spread = modes["f_spread_hz"] / F_TRUE
    assert np.all((spread > 1e-7) & (spread < 1e-4)), spread


def test_table_and_arrays_give_the_same_modes():
    per_order = _history(seed=3)
    table, shapes = stabilization_diagram(per_order)
    d = classify_poles(per_order)
    assert isinstance(d, Diagram)
    np.testing.assert_array_equal(table["status"].to_numpy(), d.status)
    np.testing.assert_array_equal(shapes, d.shapes)
    from_table = select_modes(table, shapes)
    from_arrays = select_mode_arrays(d)
    for column in from_table.columns:
        np.testing.assert_array_equal(from_table[column].to_numpy(), from_arrays[column],
                                      err_msg=column)


def test_median_estimate_and_an_empty_diagram():
    per_order = _history(seed=5)
    med = select_modes(classify_poles(per_order), estimate="median")
    np.testing.assert_allclose(med["f_hz"], F_TRUE, rtol=1e-4)
    none = select_modes(classify_poles(per_order[:1]))
    assert len(none) == 0 and "f_hz" in none.columns


def test_modes_need_the_fraction_of_orders():
    # a mode seen at 3 of 12 orders is not a mode at min_fraction 0.4 (5 orders needed)
    per_order = _history()
    short = [(m, p[1:] if i < 9 else p, s[1:] if i < 9 else s)
             for i, (m, p, s) in enumerate(per_order)]
    modes = select_mode_arrays(classify_poles(short))
    assert 205 not in np.round(modes["f_hz"]), modes["f_hz"]
    assert modes["f_hz"].size == 2, modes["f_hz"]


@pytest.mark.parametrize("m", [2, 17, 60])
def test_hessenberg_eigvals_match_numpy(m):
    rng = np.random.default_rng(m)
    a = np.triu(rng.standard_normal((m, m)), -1)
    got = np.sort_complex(hessenberg_eigvals(np.asfortranarray(a)))
    want = np.sort_complex(np.linalg.eigvals(a))
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)

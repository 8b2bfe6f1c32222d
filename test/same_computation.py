"""What "the same computation" means when results cross processes, Pythons or CPUs.

numpy's SIMD kernels (sin, exp, reductions) round differently on different CPUs, so a result
recorded on one machine differs from another's in the last bits. Floats are equal here within
a few units in the last place, with an absolute floor for values near zero; everything
discrete (integers, booleans, strings, shapes, which entries are NaN) stays exact. A change of
1e-9 to a value of order one is some 10^7 units in the last place: far outside the bound.
"""

import math
from typing import Mapping, Sequence

import numpy as np

#: Units in the last place a float may differ by (400 integrated ticks carry the first ulp).
ULPS = 64
#: Below this magnitude the ulp bound is too tight to mean anything; the bound is absolute.
FLOOR = 1e-12


def assert_same_computation(got, expected, what: str = '', ulps: int = ULPS,
                            floor: float = FLOOR) -> None:
    """Fail unless `got` is `expected` up to rounding.

    :param got: the array computed now.
    :param expected: the recorded array.
    :param what: named in the failure.
    :param ulps: units in the last place allowed.
    :param floor: absolute difference allowed near zero.
    :raises AssertionError: naming the worst element.
    """
    got, expected = np.asarray(got), np.asarray(expected)
    assert got.shape == expected.shape, f'{what}: shape {got.shape} != {expected.shape}'
    if expected.dtype.kind not in 'fc':
        assert got.dtype.kind == expected.dtype.kind and np.array_equal(got, expected), \
            f'{what}: {got!r} != {expected!r}'
        return
    assert got.dtype.kind in 'fc', f'{what}: dtype {got.dtype} against {expected.dtype}'
    assert np.array_equal(np.isnan(got), np.isnan(expected)), f'{what}: NaNs differ'
    finite = np.isfinite(expected)
    assert np.array_equal(got[~finite & ~np.isnan(expected)],
                          expected[~finite & ~np.isnan(expected)]), f'{what}: infinities differ'
    diff = np.abs(got[finite] - expected[finite])
    bound = np.maximum(ulps * np.spacing(np.abs(expected[finite])), floor)
    if np.all(diff <= bound):
        return
    worst = int(np.argmax(diff - bound))
    raise AssertionError(
        f'{what}: differs by {diff[worst]:.3g} where {bound[worst]:.3g} is allowed '
        f'({np.count_nonzero(diff > bound)} of {diff.size} elements; '
        f'expected {expected[finite][worst]!r}, got {got[finite][worst]!r})')


def assert_same_rows(got: Sequence[Mapping[str, str]], expected: Sequence[Mapping[str, str]],
                     rel: float = 1e-9) -> None:
    """Fail unless two tables have the same rows, numbers equal within `rel`.

    For results that cross processes (a Dask worker, a resumed run): each cell that reads as a
    number on both sides is compared within a relative tolerance, every other cell exactly.

    :param got: rows (dicts of cell text or values).
    :param expected: the reference rows.
    :param rel: relative tolerance of numeric cells.
    :raises AssertionError: naming the row and the column.
    """
    assert len(got) == len(expected), f'{len(got)} rows against {len(expected)}'
    for index, (row, ref) in enumerate(zip(got, expected)):
        assert list(row) == list(ref), f'row {index}: columns {list(row)} != {list(ref)}'
        for key, value in ref.items():
            a, b = _number(row[key]), _number(value)
            if a is None or b is None:
                assert row[key] == value, f'row {index}, {key}: {row[key]!r} != {value!r}'
            elif not (a == b or math.isclose(a, b, rel_tol=rel, abs_tol=FLOOR) or
                      (math.isnan(a) and math.isnan(b))):
                raise AssertionError(f'row {index}, {key}: {a!r} != {b!r} (rel {rel:g})')


def _number(value):
    """The float a cell holds, or None for text (and for booleans, which stay exact)."""
    if isinstance(value, bool):
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        return None

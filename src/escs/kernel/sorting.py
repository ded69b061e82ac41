"""A stable sort of indices, compiled.

NumPy's ``argsort(kind="mergesort")`` compiled by Numba costs about 1.2 s
to compile for each key type, in every fresh cache; this merge sort of
indices by one key, then another, about 0.25 s.
"""

from __future__ import annotations

from typing import Any

from escs.kernel.compiled import counted

__all__ = ["stable_order"]


@counted  # it returns an array it is given: counted, whoever calls it first
def stable_order(first: Any, second: Any, order: Any, scratch: Any) -> Any:  # pragma: no cover
    """Indices by ``first``, ties by ``second``, then by index.

    A bottom-up merge sort in ``order`` and ``scratch`` (each ``(n,)``
    int64, ``n`` the keys' length), stable: of equal keys (``0.0`` and
    ``-0.0`` are equal) the left one comes first, as NumPy's stable sort
    orders them.  Keys that are all NaN keep their order; keys that mix NaN
    with numbers have no order.  Returns whichever of the two arrays holds
    the indices.
    """
    n = first.shape[0]
    for i in range(n):
        order[i] = i
    source, target = order, scratch
    width = 1
    while width < n:
        for low in range(0, n, 2 * width):
            middle, high = min(low + width, n), min(low + 2 * width, n)
            i, j = low, middle
            for k in range(low, high):
                right = i == middle
                if not right and j < high:
                    a, b = source[i], source[j]
                    right = first[b] < first[a] or (first[b] == first[a] and second[b] < second[a])
                if right:
                    target[k] = source[j]
                    j += 1
                else:
                    target[k] = source[i]
                    i += 1
        source, target = target, source
        width *= 2
    return source

"""The compiled stable sort, held to NumPy's."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from escs.kernel.sorting import stable_order

keys = st.lists(
    st.tuples(
        st.sampled_from([0.0, -0.0, 1.0, -1.0, 2.5, np.inf]),  # ties, zeros of both signs
        st.sampled_from([0.0, -0.0, 3.0, -3.0]),
    ),
    max_size=70,
)


def _order(first, second):
    n = len(first)
    return stable_order(first, second, np.empty(n, np.int64), np.empty(n, np.int64))


@given(keys)
def test_the_order_is_numpys_stable_lexsort(pairs):
    first = np.array([p[0] for p in pairs], dtype=np.float64)
    second = np.array([p[1] for p in pairs], dtype=np.float64)
    assert _order(first, second).tolist() == np.lexsort((second, first)).tolist()
    assert _order(first, first).tolist() == np.argsort(first, kind="stable").tolist()


def test_keys_all_nan_keep_their_order():
    nan = np.full(9, np.nan)
    assert _order(nan, nan).tolist() == list(range(9))

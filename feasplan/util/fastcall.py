"""Fast repeated calls of small casadi Functions from numpy.

``Function.__call__`` converts numpy → DM → numpy on every call (~20 µs, far more than the
evaluation of a robot's Jacobian). ``Function.buffer()`` evaluates into memory we own;
:class:`FastCall` wraps it: ~1 µs a call. Not thread-safe (one buffer per instance).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["FastCall"]


class FastCall:
    """``fun(x) -> [out_0, out_1, …]`` for a casadi Function with one dense input.

    Outputs are returned as new numpy arrays shaped like the casadi outputs (column-major
    matrices become ``(rows, cols)`` arrays).
    """

    def __init__(self, fun: ca.Function) -> None:
        if fun.n_in() != 1:
            raise ValueError("FastCall needs a Function with one input")
        self._buf, self._eval = fun.buffer()
        self._arg = np.zeros(fun.nnz_in(0))
        self._buf.set_arg(0, memoryview(self._arg))
        if fun.nnz_in(0) != fun.numel_in(0):
            raise ValueError("FastCall needs a dense input")
        self._shapes = [fun.size_out(i) for i in range(fun.n_out())]
        self._res, self._index = [], []
        for i, (_r, _c) in enumerate(self._shapes):
            out = np.zeros(fun.nnz_out(i))
            self._buf.set_res(i, memoryview(out))
            self._res.append(out)
            sp = fun.sparsity_out(i)
            if sp.is_dense():
                self._index.append(None)
            else:  # structural zeros: scatter the non-zeros into a dense array
                rows, cols = sp.get_triplet()
                self._index.append((np.asarray(rows, int), np.asarray(cols, int)))

    def __call__(self, x: np.ndarray) -> list[np.ndarray]:
        self._arg[:] = x
        self._eval()
        outs = []
        for out, shape, index in zip(self._res, self._shapes, self._index):
            if index is None:
                outs.append(out.reshape(shape, order="F").copy())
            else:
                dense = np.zeros(shape)
                dense[index] = out
                outs.append(dense)
        return outs

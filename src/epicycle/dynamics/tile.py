"""A register-blocked multiply–accumulate for the batched kernel: :func:`accumulate`.

A batch of cases steps with the case innermost (:mod:`epicycle.dynamics.kernel`), so its
dense product and its output filter are sums of scalar weights times vectors of
:data:`TILE` neighbouring values (cases, or rows × cases). LLVM does not keep such sums
in registers when the loop over the cases has no fixed length (measured: 0.69 µs per case
and step for li2017's product at 8 cases, against ~0.13 µs here), so :func:`accumulate`
writes them out as vector instructions: :data:`TILE` accumulators of :data:`TILE` lanes,
each a chain of fused multiply–adds (``llvm.fma``) in the order of the sum's index. Every
lane gets the same operations in the same order, so a value does not depend on which lane
it sits in or what the other lanes hold, and ``llvm.fma`` rounds once per term on any
machine (with or without FMA hardware).

Eight rows of a matrix, each times a block of eight columns (the matrix's rows summed):

>>> import numpy as np
>>> from numba import njit
>>> @njit
... def rows_times_block(w, x, out):
...     accumulate(w, 0, 1, 3, x, 0, 8, 0, 3, out, 0, 8, False)
>>> w, x, out = np.arange(24.0).reshape(8, 3), np.ones((3, 8)), np.empty((8, 8))
>>> rows_times_block(w.ravel(), x.ravel(), out.ravel())
>>> bool((out == w.sum(axis=1)[:, None]).all())
True
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["TILE", "accumulate"]

#: Lanes of each accumulator and accumulators per call (eight floats fill an AVX2 register).
TILE = 8


@intrinsic
def accumulate(typingctx, weights, w_first, w_step, w_row, x, x_first, x_step, x_row, terms,
               out, out_first, out_row, onto):  # fmt: skip
    """For r < TILE: out[out_first + r·out_row + l] = Σ_p weights[w_first + p·w_step +
    r·w_row] · x[x_first + p·x_step + r·x_row + l], l < TILE lanes, p = 0 … terms − 1
    summed in that order from zero (or with ``onto`` true, from the value in ``out``: two
    calls then make one sum in one order), one rounding per term (fused multiply–add).

    ``weights``, ``x`` and ``out`` are contiguous one-dimensional arrays of one float type;
    nothing is checked (the caller keeps every index in range)."""
    sig = types.void(weights, w_first, w_step, w_row, x, x_first, x_step, x_row, terms, out,
                     out_first, out_row, onto)  # fmt: skip

    def codegen(context, builder, signature, args):
        (weights_v, w_first_v, w_step_v, w_row_v, x_v, x_first_v, x_step_v, x_row_v, terms_v,
         out_v, out_first_v, out_row_v, onto_v) = args  # fmt: skip
        scalar = context.get_value_type(signature.args[0].dtype)
        vector = ir.VectorType(scalar, TILE)
        bits = signature.args[0].dtype.bitwidth
        fma = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(vector, [vector] * 3), f"llvm.fma.v{TILE}f{bits}"
        )
        w_ptr = context.make_array(signature.args[0])(context, builder, weights_v).data
        x_ptr = context.make_array(signature.args[4])(context, builder, x_v).data
        out_ptr = context.make_array(signature.args[9])(context, builder, out_v).data
        index = context.get_value_type(types.intp)
        lane_of = ir.Constant(ir.VectorType(ir.IntType(32), TILE), [0] * TILE)
        onto_v = context.cast(builder, onto_v, signature.args[12], types.boolean)
        targets = [
            builder.bitcast(builder.gep(out_ptr, [builder.add(out_first_v, builder.mul(
                ir.Constant(index, r), out_row_v))]), vector.as_pointer())
            for r in range(TILE)
        ]  # fmt: skip
        # allocas in the entry block, which LLVM turns into registers
        sums = [cgutils.alloca_once(builder, vector) for _ in range(TILE)]
        with builder.if_else(onto_v) as (from_out, from_zero):
            with from_out:
                for total, target in zip(sums, targets, strict=True):
                    builder.store(builder.load(target, align=bits // 8), total)
            with from_zero:
                for total in sums:
                    builder.store(ir.Constant(vector, [0.0] * TILE), total)
        with cgutils.for_range(builder, terms_v) as loop:
            w_at = builder.add(w_first_v, builder.mul(loop.index, w_step_v))
            x_at = builder.add(x_first_v, builder.mul(loop.index, x_step_v))
            for r, total in enumerate(sums):
                row = ir.Constant(index, r)
                w = builder.load(builder.gep(w_ptr, [builder.add(w_at, builder.mul(row, w_row_v))]))
                w = builder.insert_element(ir.Constant(vector, ir.Undefined), w,
                                           ir.Constant(ir.IntType(32), 0))  # fmt: skip
                w = builder.shuffle_vector(w, ir.Constant(vector, ir.Undefined), lane_of)
                x_r = builder.gep(x_ptr, [builder.add(x_at, builder.mul(row, x_row_v))])
                value = builder.load(builder.bitcast(x_r, vector.as_pointer()), align=bits // 8)
                builder.store(builder.call(fma, [w, value, builder.load(total)]), total)
        for total, target in zip(sums, targets, strict=True):
            builder.store(builder.load(total), target, align=bits // 8)
        return context.get_dummy_value()

    return sig, codegen

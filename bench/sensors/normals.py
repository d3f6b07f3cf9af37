"""Standard normal draws of a numpy generator taken inside compiled loops, the same numbers numpy draws.

numba runs numpy's own ziggurat on the generator's bit stream, so a draw here is the draw
``Generator.standard_normal`` would have made, at a third of its cost and with no buffer. numba
can take a ``Generator`` argument itself, but unboxing one costs some 7 us a call (three ctypes
casts), more than a station step's arithmetic; so the bit generator's state and function
pointers are read once (:func:`pointers`) and passed as integers. The caller keeps the
generator alive while its pointers are in use. ``tests/sim/test_kernel.py`` checks the draws
against numpy's, so a numba release that changed its ziggurat would fail there, not silently.
"""

from __future__ import annotations

import ctypes

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, register_jitable
from numba.np.random.distributions import random_standard_normal

_BIT_GENERATOR = types.NumPyRandomBitGeneratorType("bit_generator")


def pointers(rng: np.random.Generator) -> np.ndarray:
    """The bit generator's state and its next_uint64, next_uint32, next_double functions, as uint64."""
    c = rng.bit_generator.ctypes
    address = [ctypes.cast(f, ctypes.c_void_p).value for f in (c.next_uint64, c.next_uint32, c.next_double)]
    return np.array([c.state.value, *address], dtype=np.uint64)


@intrinsic
def _bit_generator(typingctx, state, next_uint64, next_uint32, next_double):  # noqa: ANN001, ARG001
    """numba's bit-generator struct from the four addresses (no Python object behind it)."""
    def codegen(context, builder, signature, args):  # noqa: ANN001, ARG001
        struct = cgutils.create_struct_proxy(_BIT_GENERATOR)(context, builder)
        struct.state, struct.fnptr_next_uint64, struct.fnptr_next_uint32, struct.fnptr_next_double = args
        return struct._getvalue()
    return _BIT_GENERATOR(types.uintp, types.uintp, types.uintp, types.uintp), codegen


@register_jitable
def bit_generator(generator: np.ndarray):  # noqa: ANN201
    """The bit generator whose :func:`pointers` are given, for :func:`standard_normal` (once a call, not a draw)."""
    return _bit_generator(types.uintp(generator[0]), types.uintp(generator[1]),
                          types.uintp(generator[2]), types.uintp(generator[3]))


standard_normal = random_standard_normal
"""``standard_normal(bit_generator(p))``: the next standard normal draw (numba's port of numpy's ziggurat)."""

"""The compiled loops' normal draws are numpy's own: the same numbers, in turn, from the same generator."""

from __future__ import annotations

import numpy as np
from numba import njit

from bench.sensors.normals import bit_generator, pointers, standard_normal


@njit(cache=True)
def _fill(generator: np.ndarray, out: np.ndarray) -> None:
    bits = bit_generator(generator)
    for i in range(out.shape[0]):
        out[i] = standard_normal(bits)


def test_draws_in_a_compiled_loop_continue_numpys_stream():
    ours, theirs = np.random.default_rng(2026), np.random.default_rng(2026)
    drawn = np.empty(20_000)  # the ziggurat's rare tail and wedge branches too
    _fill(pointers(ours), drawn[:7])
    ours.standard_normal(5)  # numpy drawing from the same generator in between: one stream
    _fill(pointers(ours), drawn[7:])
    head = theirs.standard_normal(7)
    theirs.standard_normal(5)
    assert np.array_equal(drawn, np.concatenate([head, theirs.standard_normal(20_000 - 7)]))
    assert ours.standard_normal() == theirs.standard_normal()  # and numpy goes on where the loop stopped


def test_a_copied_triad_draws_from_its_own_generators():
    import copy
    import pickle

    from bench.sensors.error_model import TriadErrors
    from bench.sensors.triad import SensorTriad

    errors = TriadErrors(white_noise=np.full(3, 1e-3), bias_instability=np.full(3, 1e-4))
    zeros = np.zeros((50, 3))
    alone = SensorTriad(errors, 0.01, np.random.default_rng(4))
    first, second = alone.measure(zeros), alone.measure(zeros)
    original = SensorTriad(errors, 0.01, np.random.default_rng(4))
    copies = [copy.deepcopy(original), pickle.loads(pickle.dumps(original))]
    assert np.array_equal(original.measure(zeros), first)
    for twin in copies:
        assert np.array_equal(twin.measure(zeros), first)  # its own streams, from where the original's were
    assert np.array_equal(original.measure(zeros), second)  # the copies did not draw from the original's

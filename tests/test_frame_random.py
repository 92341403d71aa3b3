"""FrameRandom draws exactly what numpy's default_rng([seed, stream, frame]) draws, the
kernel's python and compiled runs alike."""

import numpy as np
import pytest

from vfm_drake.estimation.frame_random import (
    FrameRandom,
    frame_rng,
    link_numpy_random,
    seed_frame,
    seed_sequence_words,
    standard_normal,
    standard_uniform,
)
from vfm_drake.physics.jit import load_numba

CASES = [(0, 1, 0), (0, 2, 17), (3, 2, 2**20 + 5), (2**31 + 7, 1, 123456),
         (2**32 - 1, 2, 2**32 - 1)]


@pytest.mark.parametrize("seed, stream, frame", CASES)
def test_the_kernel_is_numpys_seed_sequence(seed, stream, frame):
    words = np.zeros(8, np.int64)
    seed_sequence_words(np.array([seed, stream, frame], np.int64), words)
    expected = np.random.SeedSequence([seed, stream, frame]).generate_state(8, np.uint32)
    assert words.tolist() == expected.tolist()


def test_the_generators_draw_what_default_rng_draws():
    rng = np.random.default_rng(4)
    for seed, stream in [(0, 1), (0, 2), (int(rng.integers(2**32)), 2)]:
        random = FrameRandom(seed, stream)
        for frame in [0, 1, 2, 255, 256, *rng.integers(0, 2**32, 20).tolist()]:
            reference = frame_rng(seed, frame, stream)
            generator = random.generator(frame)
            assert generator.standard_normal(3).tolist() == reference.standard_normal(3).tolist()
            assert generator.random() == reference.random()


def test_seeds_beyond_32_bits_fall_back_to_default_rng():
    random = FrameRandom(2**40, 2)
    assert random.generator(3).random() == frame_rng(2**40, 3, 2).random()


@pytest.mark.parametrize("seed, stream, frame", CASES)
def test_the_state_written_in_place_is_numpys_pcg64_seeding(seed, stream, frame):
    random = FrameRandom(seed, stream)
    if random._kernel is None:
        pytest.skip("numba cannot be used here: FrameRandom calls default_rng itself")
    assert random._in_place  # a little-endian 64-bit numpy: the generator's own memory
    expected = np.random.PCG64(np.random.SeedSequence([seed, stream, frame])).state
    assert random.generator(frame).bit_generator.state == expected


@pytest.mark.parametrize("in_place", [True, False])
def test_a_buffered_32_bit_draw_does_not_leak_into_the_next_frame(in_place, monkeypatch):
    if not in_place:  # the state setter's path, where the memory layout differs
        monkeypatch.setattr(FrameRandom, "_write_in_place", lambda self: False)
    random = FrameRandom(5, 2)
    for frame in (7, 8, 8, 2**31):
        generator = random.generator(frame)
        reference = frame_rng(5, frame, 2)
        assert (generator.integers(2**32, dtype=np.uint32, size=3).tolist()
                == reference.integers(2**32, dtype=np.uint32, size=3).tolist())
        assert generator.standard_normal(2).tolist() == reference.standard_normal(2).tolist()


def test_a_copy_draws_from_its_own_generator():
    import copy
    import pickle

    random = FrameRandom(9, 2)
    for twin in (copy.deepcopy(random), pickle.loads(pickle.dumps(random))):
        assert twin.generator(4).standard_normal(3).tolist() == (
            frame_rng(9, 4, 2).standard_normal(3).tolist())
        assert random.generator(5).random() == frame_rng(9, 5, 2).random()


def test_a_compiled_kernel_draws_what_default_rng_draws():
    """seed_frame, then standard_normal and standard_uniform in a compiled kernel: numpy's
    own functions on the FrameRandom's generator, so default_rng's numbers, and the
    Python generator left where the kernel's draws left it."""
    numba = load_numba()
    random = FrameRandom(2**31 + 3, 2)
    if numba is None or random.kernel_state is None or not link_numpy_random(numba):
        pytest.skip("numba, or numpy's random functions, cannot be used here")

    @numba.njit
    def draw(seeding, frame, pcg, buffered, bitgen, out):
        seed_frame(seeding, frame, pcg, buffered)
        for i in range(len(out) - 1):
            out[i] = standard_normal(bitgen)
        out[-1] = standard_uniform(bitgen)

    out = np.zeros(4)
    for frame in (0, 1, 77, 2**32 - 1):
        draw(*random.kernel_state[:1], frame, *random.kernel_state[1:], out)
        reference = frame_rng(2**31 + 3, frame, 2)
        assert out.tolist() == [*reference.standard_normal(3).tolist(), reference.random()]
        assert random._generator.random() == reference.random()

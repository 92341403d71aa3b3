"""FrameRandom draws exactly what numpy's default_rng([seed, stream, frame]) draws, the
kernel's python and compiled runs alike."""

import numpy as np
import pytest

from vfm_drake.estimation.frame_random import FrameRandom, frame_rng, seed_sequence_words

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

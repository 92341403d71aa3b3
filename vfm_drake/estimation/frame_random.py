"""The random numbers of one camera frame: numpy's ``default_rng([seed, stream, frame])``,
a pure function of (seed, stream, frame), so a run is reproducible and independent of
how often anything is evaluated, made in about 3 us instead of 18.

numpy builds that generator from a SeedSequence (hashing the three words into a pool of
four, 5 us) and seeds a PCG64 from it (4 us), and a Generator around it (9 us more from
Python). FrameRandom computes the same SeedSequence words in a compiled kernel (numpy's
algorithm: bit_generator.pyx, SeedSequence.mix_entropy and generate_state), seeds the
PCG64 the way numpy does (pcg64_set_seed: pcg_setseq_128_srandom_r) and sets that state
on one reused generator. The draws are bit-identical to default_rng's
(tests/test_frame_random.py); without numba it calls default_rng itself.
"""

from __future__ import annotations

import numpy as np

from vfm_drake.physics.jit import compile_kernel

_M32 = 0xFFFFFFFF
_M128 = (1 << 128) - 1
# SeedSequence's hash constants (numpy/random/bit_generator.pyx).
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R = 0xCA01F9DD, 0x4973F715
# PCG64's 128-bit LCG multiplier (pcg64.h: PCG_DEFAULT_MULTIPLIER_128).
_PCG_MULTIPLIER = (2549297995355413924 << 64) + 4865540595714422341


def frame_rng(seed: int, frame: int, stream: int) -> np.random.Generator:
    """The random generator of one frame, a new one (the reference FrameRandom matches)."""
    return np.random.default_rng([seed, stream, frame])


def seed_sequence_words(entropy, words):
    """SeedSequence(entropy).generate_state(len(words), uint32) into ``words`` (int64
    array; ``entropy``: int64 array of words below 2**32), for a pool of four words.
    Python ints when interpreted (int()); compiled, int64 products wrap, and the masks
    keep the same low 32 bits."""
    hash_const = _INIT_A
    pool = np.zeros(4, np.int64)
    for i in range(4):
        value = int(entropy[i]) if i < len(entropy) else 0
        value = (value ^ hash_const) & _M32
        hash_const = (hash_const * _MULT_A) & _M32
        value = (value * hash_const) & _M32
        pool[i] = value ^ (value >> 16)
    for source in range(4 + max(0, len(entropy) - 4)):
        for target in range(4):
            if source < 4 and source == target:
                continue
            value = int(pool[source]) if source < 4 else int(entropy[source])
            value = (value ^ hash_const) & _M32
            hash_const = (hash_const * _MULT_A) & _M32
            value = (value * hash_const) & _M32
            value ^= value >> 16
            mixed = (_MIX_MULT_L * int(pool[target]) - _MIX_MULT_R * value) & _M32
            pool[target] = mixed ^ (mixed >> 16)
    hash_const = _INIT_B
    for i in range(len(words)):
        value = (int(pool[i % 4]) ^ hash_const) & _M32
        hash_const = (hash_const * _MULT_B) & _M32
        value = (value * hash_const) & _M32
        words[i] = value ^ (value >> 16)


def pcg64_state(words) -> tuple[int, int]:
    """(state, increment) of numpy's PCG64 seeded by the eight SeedSequence words."""
    w = [int(v) for v in words]
    seed = (w[1] << 96) | (w[0] << 64) | (w[3] << 32) | w[2]
    sequence = (w[5] << 96) | (w[4] << 64) | (w[7] << 32) | w[6]
    increment = ((sequence << 1) | 1) & _M128
    state = (increment + seed) & _M128  # one LCG step from 0, plus the seed
    return (state * _PCG_MULTIPLIER + increment) & _M128, increment


class FrameRandom:
    """``generator(frame)``: a Generator in the state of ``frame_rng(seed, frame,
    stream)``; the same object each call (draw from it before the next call)."""

    def __init__(self, seed: int, stream: int):
        self._seed, self._stream = int(seed), int(stream)
        self._entropy = np.array([self._seed, self._stream, 0], np.int64)
        self._words = np.zeros(8, np.int64)
        self._kernel = None
        if 0 <= self._seed <= _M32 and 0 <= self._stream <= _M32:
            self._kernel = compile_kernel(seed_sequence_words, (self._entropy, self._words),
                                          name="seed_sequence_words")
        self._bit_generator = np.random.PCG64()
        self._generator = np.random.Generator(self._bit_generator)

    def generator(self, frame: int) -> np.random.Generator:
        if self._kernel is None or not 0 <= frame <= _M32:
            return frame_rng(self._seed, frame, self._stream)
        self._entropy[2] = frame
        self._kernel(self._entropy, self._words)
        state, increment = pcg64_state(self._words)
        self._bit_generator.state = {"bit_generator": "PCG64",
                                     "state": {"state": state, "inc": increment},
                                     "has_uint32": 0, "uinteger": 0}
        return self._generator

"""The random numbers of one camera frame: numpy's ``default_rng([seed, stream, frame])``,
a pure function of (seed, stream, frame), so a run is reproducible and independent of
how often anything is evaluated, made in about 1 us instead of 18.

numpy builds that generator from a SeedSequence (hashing the three words into a pool of
four, 5 us) and seeds a PCG64 from it (4 us), and a Generator around it (9 us more from
Python). FrameRandom computes the same SeedSequence words (numpy's algorithm:
bit_generator.pyx, SeedSequence.mix_entropy and generate_state) and the PCG64 state seeded
from them the way numpy does (pcg64_set_seed: pcg_setseq_128_srandom_r) in one compiled
kernel, which writes that state into one reused generator's memory (its ctypes state
address; checked once against the ``state`` setter, which is used instead where the
layout differs). The draws are bit-identical to default_rng's (tests/test_frame_random.py);
without numba it calls default_rng itself.

A compiled kernel can also draw a frame's numbers itself (``kernel_state``, ``seed_frame``,
``standard_normal``, ``standard_uniform``): numpy's own C functions that Generator's
``standard_normal`` and ``random`` call (random_standard_normal and
random_standard_uniform, numpy's C API for extensions, numpy/random/c_distributions.pxd,
exported by numpy.random._generator), linked into the compiled code by name, on the same
generator: the same numbers by construction.
"""

from __future__ import annotations

import ctypes

import numpy as np

from vfm_drake.physics.jit import compile_kernel, jitable

_M32 = 0xFFFFFFFF
_M128 = (1 << 128) - 1
# SeedSequence's hash constants (numpy/random/bit_generator.pyx).
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R = 0xCA01F9DD, 0x4973F715
# PCG64's 128-bit LCG multiplier (pcg64.h: PCG_DEFAULT_MULTIPLIER_128).
_PCG_MULTIPLIER = (2549297995355413924 << 64) + 4865540595714422341
_PCG_MULTIPLIER_HIGH, _PCG_MULTIPLIER_LOW = 2549297995355413924, 4865540595714422341


def frame_rng(seed: int, frame: int, stream: int) -> np.random.Generator:
    """The random generator of one frame, a new one (the reference FrameRandom matches)."""
    return np.random.default_rng([seed, stream, frame])


@jitable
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


def _product_128(a, b):
    """(high, low) 64-bit words of the product of the uint64 ``a`` and ``b`` (compiled:
    uint64 arithmetic wraps modulo 2**64)."""
    mask, shift = np.uint64(_M32), np.uint64(32)
    a_lo, a_hi, b_lo, b_hi = a & mask, a >> shift, b & mask, b >> shift
    low_low, low_high, high_low = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo
    middle = (low_low >> shift) + (low_high & mask) + (high_low & mask)
    return (a_hi * b_hi + (low_high >> shift) + (high_low >> shift) + (middle >> shift),
            (low_low & mask) | (middle << shift))


def _word_pair(high, low):
    """The uint64 (high << 32) | low of two words below 2**32 (int64)."""
    return (np.uint64(high) << np.uint64(32)) | np.uint64(low)


def frame_pcg64_state(entropy, words, pcg, buffered):
    """seed_sequence_words(entropy, words), then numpy's PCG64 state seeded by them (what
    pcg64_state computes) into ``pcg`` (uint64 array: state low, state high, increment
    low, increment high: a __uint128_t pair's memory on a little-endian machine), and
    ``buffered`` (uint32 array: has_uint32, uinteger) zeroed. For the compiled kernel only
    (interpreted numpy scalars warn when they wrap)."""
    seed_sequence_words(entropy, words)
    one = np.uint64(1)
    seed_high, seed_low = _word_pair(words[1], words[0]), _word_pair(words[3], words[2])
    sequence_high, sequence_low = _word_pair(words[5], words[4]), _word_pair(words[7], words[6])
    increment_high = (sequence_high << one) | (sequence_low >> np.uint64(63))
    increment_low = (sequence_low << one) | one
    # state = increment + seed, then state * multiplier + increment, modulo 2**128.
    state_low = increment_low + seed_low
    state_high = increment_high + seed_high + (one if state_low < increment_low else
                                               np.uint64(0))
    multiplier_high, multiplier_low = np.uint64(_PCG_MULTIPLIER_HIGH), np.uint64(
        _PCG_MULTIPLIER_LOW)
    high, low = _product_128(state_low, multiplier_low)
    high += state_high * multiplier_low + state_low * multiplier_high
    state_low = low + increment_low
    state_high = high + increment_high + (one if state_low < low else np.uint64(0))
    pcg[0], pcg[1], pcg[2], pcg[3] = state_low, state_high, increment_low, increment_high
    buffered[0], buffered[1] = 0, 0


jitable(_product_128)
jitable(_word_pair)
jitable(frame_pcg64_state)


@jitable
def seed_frame(seeding, frame, pcg, buffered):
    """Compiled only: puts the generator of a FrameRandom's ``kernel_state`` (``seeding``,
    ``pcg``, ``buffered``) in the state of ``frame``, as ``generator(frame)`` does (``frame``
    in [0, 2**32))."""
    seeding[2] = frame
    frame_pcg64_state(seeding[:3], seeding[3:], pcg, buffered)


def standard_normal(bitgen: int) -> float:
    """Compiled only: one draw of Generator.standard_normal from the generator whose
    ``bitgen_t`` is at address ``bitgen`` (``kernel_state``'s last item)."""
    raise NotImplementedError("standard_normal runs compiled only")


def standard_uniform(bitgen: int) -> float:
    """Compiled only: one draw of Generator.random, as standard_normal."""
    raise NotImplementedError("standard_uniform runs compiled only")


_LINKED = {}


def _calling(external):
    """An overload's typing function whose implementation calls ``external``."""
    def typing(bitgen):
        return lambda bitgen: external(bitgen)
    return typing


def link_numpy_random(numba) -> bool:
    """Makes ``standard_normal`` and ``standard_uniform`` compile to calls of numpy's
    random_standard_normal and random_standard_uniform(bitgen_t *), found in
    numpy.random._generator's exported symbols and registered with LLVM under names of
    our own (so that cached code links to them in every process); once per process.
    False when they cannot be found (a numpy built otherwise). The address is passed as
    a 64-bit integer, which the C calling convention passes as it passes a pointer."""
    if "linked" in _LINKED:
        return _LINKED["linked"]
    _LINKED["linked"] = False
    try:
        import llvmlite.binding as llvm
        import numpy.random._generator as generator_module
        from numba.extending import overload

        library = ctypes.CDLL(generator_module.__file__)
        functions = {stub: ctypes.cast(getattr(library, name), ctypes.c_void_p).value
                     for stub, name in ((standard_normal, "random_standard_normal"),
                                        (standard_uniform, "random_standard_uniform"))}
    except (ImportError, OSError, AttributeError):
        return False
    if ctypes.sizeof(ctypes.c_void_p) != 8 or None in functions.values():
        return False
    for stub, address in functions.items():
        symbol = f"vfm_drake_numpy_{stub.__name__}"
        llvm.add_symbol(symbol, address)
        external = numba.types.ExternalFunction(symbol, numba.types.float64(numba.types.int64))
        overload(stub)(_calling(external))
    _LINKED["linked"] = True
    return True


class FrameRandom:
    """``generator(frame)``: a Generator in the state of ``frame_rng(seed, frame,
    stream)``; the same object each call (draw from it before the next call)."""

    def __init__(self, seed: int, stream: int):
        self._seed, self._stream = int(seed), int(stream)
        # The SeedSequence's entropy (seed, stream, frame) and its eight words, in one array.
        self._seeding = np.zeros(11, np.int64)
        self._entropy, self._words = self._seeding[:3], self._seeding[3:]
        self._entropy[:2] = self._seed, self._stream
        self._bit_generator = np.random.PCG64()
        self._generator = np.random.Generator(self._bit_generator)
        # The generator's memory once checked, else scratch arrays.
        self._pcg, self._buffered = np.zeros(4, np.uint64), np.zeros(2, np.uint32)
        self._kernel = None
        if 0 <= self._seed <= _M32 and 0 <= self._stream <= _M32:
            self._kernel = compile_kernel(
                frame_pcg64_state, (self._entropy, self._words, self._pcg, self._buffered),
                name="frame_pcg64_state")
        self._in_place = self._kernel is not None and self._write_in_place()

    def __reduce__(self):
        # A copy or a pickle is a new FrameRandom: its arrays would not be the new
        # generator's memory.
        return FrameRandom, (self._seed, self._stream)

    def _write_in_place(self) -> bool:
        """Points ``_pcg`` and ``_buffered`` at the generator's memory (numpy's
        pcg64_state: a pointer to the pcg64_random_t of two 128-bit words, then has_uint32
        and uinteger) when writing there gives what the ``state`` setter gives; else
        leaves them scratch arrays and returns False."""
        address = self._bit_generator.ctypes.state_address
        pointer = ctypes.c_void_p.from_address(address).value
        if not pointer or ctypes.sizeof(ctypes.c_void_p) != 8:
            return False
        pcg = np.ctypeslib.as_array((ctypes.c_uint64 * 4).from_address(pointer))
        buffered = np.ctypeslib.as_array((ctypes.c_uint32 * 2).from_address(address + 8))
        self._generator.integers(2**32, dtype=np.uint32)  # sets has_uint32 and uinteger
        self._entropy[2] = 1
        self._kernel(self._entropy, self._words, pcg, buffered)
        wanted = {"state": dict(zip(("state", "inc"), pcg64_state(self._words))),
                  "has_uint32": 0, "uinteger": 0}
        state = self._bit_generator.state
        if any(state[key] != value for key, value in wanted.items()):
            self._bit_generator.state = np.random.PCG64().state  # undo the write
            return False
        self._pcg, self._buffered = pcg, buffered
        return True

    @property
    def kernel_state(self):
        """(seeding (int64 array), pcg (uint64 array), buffered (uint32 array), bitgen
        (int)): what a compiled kernel passes to ``seed_frame`` and, for ``bitgen``, to
        ``standard_normal`` and ``standard_uniform``, to draw a frame's numbers from this
        FrameRandom's generator; None unless the seeding kernel writes the generator's
        own memory (``frame`` must then be in [0, 2**32), as ``generator`` checks)."""
        if not self._in_place:
            return None
        return (self._seeding, self._pcg, self._buffered,
                int(self._bit_generator.ctypes.bit_generator.value))

    def generator(self, frame: int) -> np.random.Generator:
        if self._kernel is None or not 0 <= frame <= _M32:
            return frame_rng(self._seed, frame, self._stream)
        self._entropy[2] = frame
        self._kernel(self._entropy, self._words, self._pcg, self._buffered)
        if not self._in_place:
            state, increment = pcg64_state(self._words)
            self._bit_generator.state = {"bit_generator": "PCG64",
                                         "state": {"state": state, "inc": increment},
                                         "has_uint32": 0, "uinteger": 0}
        return self._generator

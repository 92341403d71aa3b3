"""Compiling the kernels with numba, and running them interpreted when it cannot.

A kernel marked ``@jitable`` is a plain Python function: called from Python it runs
interpreted (the reference, ``simulation.kernels: python``); a loop compiled by
``compile_kernel`` calls it compiled (numba's register_jitable). Both execute the same
floating-point operations in the same order, so they give the same numbers. Two functions
of ``math`` need care: the kernels call ``hypot`` below, which compiles to CPython's own
algorithm (numba's math.hypot is C's, which differs in the last bit for about 1 % of
arguments; the port is bit-identical above DBL_MIN, 2.2e-308), and ``fmod``, which numba
does not compile from ``math``.

numba is imported only when a compiled kernel is first asked for. Compiled code is cached
on disk (numba's ``cache=True``: NUMBA_CACHE_DIR if set and writable, else the package's
__pycache__, else the user's cache directory) and reused by later runs and processes; the
cache is keyed by the source of every kernel module, not only of the compiled loop's own
file as numba's is, so that editing a kernel recompiles. When numba cannot be imported, or
no cache directory can be written, one line on stderr says so and what happens instead.
"""

from __future__ import annotations

import hashlib
import inspect
import math
import os
import sys
import time

import numpy as np

_JITABLE = []
_BAKED_IN = set()  # source files of what compiled kernels hold as constants
_DISPATCHERS = {}
_ENTRIES = {}
_SAID = set()
# What load_numba and compile_kernel did in this process, for the benchmark: the seconds
# numba's import and registering the kernels took; per kernel name, the seconds its
# compilation or loading took and whether it came from the disk cache.
STATUS = {"numba": None, "import_seconds": None, "cache_dir": None, "kernels": {}}


def jitable(function):
    """Marks a scalar kernel that compiled loops may call (returned unchanged)."""
    _JITABLE.append(function)
    return function


def constants_from(*modules) -> None:
    """Marks ``modules`` as defining what compiled kernels hold as constants (a state
    layout, enum values): their sources join the cache key, so editing them recompiles."""
    _BAKED_IN.update(inspect.getfile(module) for module in modules)


def fmod(a: float, b: float) -> float:
    """C's fmod, interpreted (math.fmod) and compiled (numpy.fmod lowers to the same)."""
    return math.fmod(a, b)


def hypot(x: float, y: float) -> float:
    """math.hypot, interpreted and compiled (as ``cpython_hypot``)."""
    return math.hypot(x, y)


_SPLIT = 134217729.0  # 2**27 + 1: Veltkamp's split of a double into two halves
_DBL_MIN = 2.2250738585072014e-308


@jitable
def _exact_product(a, b):
    """(p, e) with p = fl(a b) and p + e = a b exactly (Dekker), barring underflow."""
    p = a * b
    c = _SPLIT * a
    a_hi = c - (c - a)
    a_lo = a - a_hi
    c = _SPLIT * b
    b_hi = c - (c - b)
    b_lo = b - b_hi
    return p, ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


@jitable
def _add_product(total, frac1, frac2, a, b):
    """Adds a b to the compensated sum total + frac1 + frac2 (|total| >= |a b|)."""
    product, error = _exact_product(a, b)
    new_total = total + product
    return new_total, frac1 + error, frac2 + ((total - new_total) + product)


def cpython_hypot(x, y):
    """CPython's math.hypot (vector_norm in Modules/mathmodule.c, 3.10 on) for two
    arguments, in Python that numba compiles: the sum of the exact squares of the scaled
    arguments, its square root and one differential correction. The exact products are
    Dekker's where CPython 3.12 uses fma: both are exact. Bit-identical to math.hypot
    when the larger argument exceeds DBL_MIN; within an ulp below (CPython 3.11)."""
    x, y = abs(x), abs(y)
    largest = 0.0  # the largest argument that is not NaN, as CPython finds it
    if x > largest:
        largest = x
    if y > largest:
        largest = y
    if math.isinf(largest):
        return largest
    if math.isnan(x) or math.isnan(y):
        return math.nan
    if largest == 0.0:
        return largest
    unscale = 1.0
    exponent = math.frexp(largest)[1]
    if exponent < -1023:  # subnormal: ldexp(1, -exponent) would overflow
        x, y, largest, unscale = x / _DBL_MIN, y / _DBL_MIN, largest / _DBL_MIN, _DBL_MIN
        exponent = math.frexp(largest)[1]
    scale = math.ldexp(1.0, -exponent)
    x, y = x * scale, y * scale
    total, frac1, frac2 = _add_product(1.0, 0.0, 0.0, x, x)
    total, frac1, frac2 = _add_product(total, frac1, frac2, y, y)
    h = math.sqrt(total - 1.0 + (frac1 + frac2))
    total, frac1, frac2 = _add_product(total, frac1, frac2, -h, h)
    h += (total - 1.0 + (frac1 + frac2)) / (2.0 * h)
    return unscale * (h / scale)


def say_once(text: str) -> None:
    """One line on stderr, once per process."""
    if text not in _SAID:
        _SAID.add(text)
        print(f"vfm_drake: {text}", file=sys.stderr, flush=True)


def load_numba():
    """numba, with the jitable kernels registered, or None (after one line on stderr) when
    it cannot be imported."""
    start = time.perf_counter()
    try:
        import numba
    except Exception as error:  # ImportError, or a broken install
        say_once(f"numba is not importable ({type(error).__name__}: {error}): running the "
                 "python kernels, several times slower (install numba, or set "
                 "simulation.kernels: python to silence this)")
        return None
    from numba.extending import overload, register_jitable

    if STATUS["numba"] is None:
        @overload(fmod)
        def _fmod(a, b):
            return lambda a, b: np.fmod(a, b)

        @overload(hypot)
        def _hypot(x, y):
            return cpython_hypot

        STATUS["numba"] = numba.__version__
        STATUS["import_seconds"] = time.perf_counter() - start
    for function in _JITABLE:
        if not getattr(function, "_vfm_registered", False):
            register_jitable(function)
            function._vfm_registered = True
    return numba


def _kernel_source_digest(function) -> str:
    files = sorted({__file__, *_BAKED_IN, *(inspect.getfile(f) for f in (*_JITABLE, function))})
    digest = hashlib.sha256()
    for name in files:
        with open(name, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def _cached_dispatcher(numba, function):
    """njit(cache=True) keyed by all kernel sources, or uncached with a message."""
    from numba.core.caching import FunctionCache

    digest = _kernel_source_digest(function)

    class KernelSourceCache(FunctionCache):
        def _index_key(self, sig, codegen):
            return (*super()._index_key(sig, codegen), digest)

    try:
        dispatcher = numba.njit(cache=True)(function)
    except RuntimeError:  # numba found no writable cache directory
        say_once("numba cannot write a cache (NUMBA_CACHE_DIR, the package's __pycache__ "
                 "and the user cache directory are not writable): the kernels are compiled "
                 "again in every process, a few seconds each")
        return numba.njit(function)
    dispatcher._cache = KernelSourceCache(function)
    where = dispatcher._cache.cache_path
    wanted = os.environ.get("NUMBA_CACHE_DIR", "")
    if wanted and not os.path.abspath(where).startswith(os.path.abspath(wanted)):
        say_once(f"NUMBA_CACHE_DIR={wanted} is not writable: numba caches the kernels in "
                 f"{where} instead")
    STATUS["cache_dir"] = where
    return dispatcher


def compile_kernel(function, example_args, name: str):
    """The compiled entry point of ``function`` for arguments of the types of
    ``example_args`` (compiled once per process, loaded from the disk cache when it can
    be), or None when numba is not importable or fails to compile it (after one line on
    stderr: the caller runs ``function`` interpreted). Calling the entry point skips
    numba's type dispatch, which costs microseconds for tuple arguments: the caller
    passes arguments of exactly those types. STATUS records the seconds it took under
    ``name``."""
    key = (function, tuple(type(a) for a in example_args))
    if key in _ENTRIES:
        return _ENTRIES[key]
    numba = load_numba()
    if numba is None:
        return None
    start = time.perf_counter()
    if function not in _DISPATCHERS:
        _DISPATCHERS[function] = _cached_dispatcher(numba, function)
    dispatcher = _DISPATCHERS[function]
    hits = sum(dispatcher.stats.cache_hits.values())
    try:
        entry = dispatcher.compile(tuple(numba.typeof(a) for a in example_args))
    except Exception as error:  # a numba that cannot compile it: run it interpreted
        say_once(f"numba {numba.__version__} cannot compile {name} "
                 f"({type(error).__name__}: {str(error).splitlines()[0]}): running it "
                 "interpreted, several times slower")
        _ENTRIES[key] = None
        return None
    STATUS["kernels"][name] = {
        "seconds": time.perf_counter() - start,
        "from_cache": sum(dispatcher.stats.cache_hits.values()) > hits}
    _ENTRIES[key] = entry
    return entry

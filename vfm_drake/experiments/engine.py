"""Where an experiment's independent simulations run: in this process, on a local process
pool (``local``, the default) or on a Ray cluster (``ray``, the optional extra
``pip install -e ".[cluster]"``; docs/cluster.md).

Every experiment hands its jobs, each with its own seed, to ``run_unordered`` and gets the
results as they finish, so the results do not depend on the engine or on the number of
workers (only their order and the wall-clock times do).

The local pool forks its workers on Linux: a forked worker starts in 0.07-0.10 s against
1.8-2.3 s for a spawned one (which imports numpy, numba and Drake afresh). Forking is safe
here because a job's Drake objects (diagram, simulator, contexts) are built inside the
worker from a plain Scenario; the parent holds none while the pool runs. Elsewhere (macOS,
Windows, where forking a process with system frameworks loaded is not safe) the pool
spawns.

The pool's workers end with this process: on any exception (a KeyboardInterrupt, the
command line's SIGTERM) the pool is terminated before it propagates, workers ignore SIGINT
(a terminal's Ctrl+C reaches the whole process group: this process stops them), and a
worker whose parent has died (SIGKILL) exits within PARENT_POLL_S, as do the workers of
``spawn_pool`` (the identification's). On Ray, the tasks not
finished are cancelled; a Ray instance this process started ends with it.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import functools
import multiprocessing
import os
import signal
import socket
import sys
import threading
import time

from vfm_drake.errors import InputError

ENGINES = ("local", "ray")
# How often a pool worker checks that its parent lives [s].
PARENT_POLL_S = 0.1
# How long to try reaching a Ray head at HOST:PORT before saying it cannot be reached [s].
RAY_CONNECT_TIMEOUT_S = 5.0
# A pool worker's parent (set by _start_worker in the worker).
_PARENT_PID = None
RAY_MISSING = ('--engine ray needs Ray, which is not installed: pip install -e ".[cluster]" '
               '(or pip install "ray>=2.60")')


@dc.dataclass(frozen=True)
class Engine:
    """``kind`` "local": ``workers`` processes of this machine (1: this process). "ray": a
    Ray cluster at ``ray_address`` ("auto": the one ``ray start`` runs on this machine;
    HOST:PORT: a head node's GCS), or with None a Ray instance started here with
    ``workers`` CPUs."""

    kind: str = "local"
    workers: int = 1
    ray_address: str | None = None


def pool_context():
    """The multiprocessing context of the local pool: fork on Linux, else spawn (module
    docstring)."""
    return multiprocessing.get_context("fork" if sys.platform == "linux" else "spawn")


@contextlib.contextmanager
def run_unordered(engine: Engine, function, jobs):
    """A context manager giving an iterator of ``function(job)`` for every job, in the
    order they finish. ``function`` must be a module-level function (workers import it).
    Leaving the context stops what is still running."""
    jobs = list(jobs)
    if engine.kind == "ray":
        with _ray_session(engine) as ray:
            results = _ray_results(ray, function, jobs)
            try:
                yield results
            finally:
                results.close()
        return
    processes = min(engine.workers, len(jobs))
    if processes <= 1:
        yield map(function, jobs)
        return
    with pool_context().Pool(processes, initializer=_start_worker,
                             initargs=(os.getpid(),)) as pool:
        yield pool.imap_unordered(functools.partial(_orphan_checked, function), jobs)


def run_ordered(engine: Engine, function, jobs, *, progress=None) -> list:
    """``[function(job) for job in jobs]`` on ``engine``; ``progress`` gets the fraction
    done as each finishes."""
    jobs = list(jobs)
    indexed = [(i, function, job) for i, job in enumerate(jobs)]
    results = [None] * len(jobs)
    with run_unordered(engine, _indexed_call, indexed) as finished:
        for done, (i, result) in enumerate(finished, start=1):
            results[i] = result
            if progress:
                progress(done / len(jobs))
    return results


def _indexed_call(item):
    i, function, job = item
    return i, function(job)


def _orphan_checked(function, job):
    """``function(job)`` in a pool worker; a worker whose parent died during the job ends
    here, silently, instead of failing to send the result into the closed pipe (a
    traceback on the dead parent's stderr, within the watch thread's PARENT_POLL_S)."""
    result = function(job)
    if os.getppid() != _PARENT_PID:
        os._exit(1)
    return result


def _start_worker(parent_pid: int) -> None:
    """A pool worker's start: SIGINT ignored (the parent stops the pool), SIGTERM (the
    pool's terminate) ending it at once whatever handler a forked worker inherited, and the
    parent watch."""
    global _PARENT_PID
    _PARENT_PID = parent_pid
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    watch_parent(parent_pid)


def watch_parent(parent_pid: int) -> None:
    """Starts a daemon thread that ends this process within PARENT_POLL_S once
    ``parent_pid`` is no longer its parent (the parent died: SIGKILL, or a SIGTERM that
    left it no time to stop its pool)."""
    def watch():
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def spawn_pool(processes: int, initializer, initargs=()):
    """A spawned multiprocessing Pool of ``processes`` workers, each running
    ``initializer(*initargs)`` after the parent watch, so that no worker outlives this
    process (``initializer`` must be a module-level function)."""
    return multiprocessing.get_context("spawn").Pool(
        processes, initializer=_start_watched,
        initargs=(os.getpid(), initializer, tuple(initargs)))


def _start_watched(parent_pid: int, initializer, initargs) -> None:
    watch_parent(parent_pid)
    initializer(*initargs)


def import_ray():
    """The ray module, or InputError saying how to install it."""
    try:
        import ray
    except ImportError:
        raise InputError(RAY_MISSING) from None
    return ray


@contextlib.contextmanager
def _ray_session(engine: Engine):
    """Ray, connected: to the running instance if this process has one (left running),
    else by ``engine`` (and shut down at the end). InputError if the address cannot be
    reached."""
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    address = engine.ray_address
    if address not in (None, "auto"):
        _check_reachable(address)
    # "local": a new instance, even where `ray start` runs one.
    options = ({"address": "local", "num_cpus": engine.workers, "include_dashboard": False}
               if address is None else {"address": address})
    try:
        with _stderr_silenced() if address is not None else contextlib.nullcontext():
            ray.init(**options, log_to_driver=False, logging_level="ERROR",
                     configure_logging=True)
    except ConnectionError as e:
        reason = ("no Ray cluster runs on this machine" if address == "auto"
                  else " ".join(str(e).split())[:200])
        raise InputError(f"--ray-address {address} cannot be reached: {reason} (start one "
                         "with `ray start --head`, docs/cluster.md)") from None
    try:
        yield ray
    finally:
        ray.shutdown()


@contextlib.contextmanager
def _stderr_silenced():
    """File descriptor 2 to /dev/null: Ray's core logs each retry to reach a cluster there
    (once a second for a minute); the InputError says it once."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _check_reachable(address: str) -> None:
    """InputError unless a TCP connection to ``address`` (HOST:PORT) opens within
    RAY_CONNECT_TIMEOUT_S (Ray itself retries for a minute before it gives up)."""
    host, _, port = address.rpartition(":")
    try:
        with socket.create_connection((host.strip("[]"), int(port)),
                                      timeout=RAY_CONNECT_TIMEOUT_S):
            pass
    except (OSError, ValueError) as e:
        reason = getattr(e, "strerror", None) or str(e) or type(e).__name__
        raise InputError(f"--ray-address {address} cannot be reached: {reason} (start one "
                         "there with `ray start --head`, docs/cluster.md)") from None


def _ray_results(ray, function, jobs):
    """``function(job)`` as Ray tasks of one CPU each, yielded as they finish; the tasks
    not finished are cancelled when the iteration stops early."""
    remote = ray.remote(num_cpus=1, max_retries=0)(function)
    pending = [remote.remote(job) for job in jobs]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for task in pending:
            ray.cancel(task, force=True)

"""The engines' contract without Ray running: results in the jobs' order whatever order
they finish in, and one clear line (exit status 2) when Ray is asked for and missing, its
address is malformed or cannot be reached, or --ray-address comes without --engine ray."""

import os
import sys
import time

import pytest

from vfm_drake.cli import main
from vfm_drake.experiments.engine import Engine, pool_context, run_ordered


def _slow_square(x):
    time.sleep(0.05 * (3 - x))  # the first job finishes last
    return x * x, os.getpid()


def test_results_come_in_the_jobs_order_from_several_workers():
    fractions = []
    results = run_ordered(Engine(workers=2), _slow_square, range(4),
                          progress=fractions.append)
    assert [value for value, _ in results] == [0, 1, 4, 9]
    assert len({pid for _, pid in results} - {os.getpid()}) == 2  # two worker processes
    assert fractions == [0.25, 0.5, 0.75, 1.0]


def test_the_local_pool_forks_on_linux():
    """A forked worker starts in a tenth of a second, a spawned one in two (it imports
    numpy, numba and Drake again); a job's Drake objects are built in the worker."""
    expected = "fork" if sys.platform == "linux" else "spawn"
    assert pool_context().get_start_method() == expected


@pytest.mark.parametrize("argv, message", [
    (["campaign", "--ray-address", "auto"],
     "--ray-address auto is not allowed with --engine local: must come with --engine ray"),
    (["tasks", "--engine", "ray", "--ray-address", "head"],
     "--ray-address head is not allowed: must be auto or HOST:PORT"),
    (["cyclic", "--engine", "ray", "--ray-address", "head:99999"],
     "--ray-address head:99999 is not allowed: must be auto or HOST:PORT"),
    (["robustness", "--engine", "ray", "--ray-address", "127.0.0.1:1"],
     "--ray-address 127.0.0.1:1 cannot be reached: Connection refused"),
])
def test_a_bad_engine_request_is_one_line(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err


def test_ray_asked_for_and_not_installed_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert main(["sweep-frequency", "--engine", "ray"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ('vfm-drake sweep-frequency: error: --engine ray needs Ray, which is not '
                   'installed: pip install -e ".[cluster]" (or pip install "ray>=2.60")')


@pytest.mark.parametrize("parent_alive", [True, False])
def test_a_worker_whose_parent_died_ends_silently_after_its_job(parent_alive):
    """A job finishing after its parent's death (SIGKILL) would fail to send its result
    into the closed pipe, with a traceback on the campaign's stderr: the worker ends."""
    import subprocess

    parent = "os.getppid()" if parent_alive else "-1"
    script = ("import os; import vfm_drake.experiments.engine as engine; "
              f"engine._PARENT_PID = {parent}; "
              "print(engine._orphan_checked(abs, -3)); print('sent')")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=60)
    assert (run.returncode, run.stdout.split(), run.stderr) == (
        (0, ["3", "sent"], "") if parent_alive else (1, [], ""))


def test_a_spawned_pool_s_workers_end_with_their_killed_parent():
    """The identification's spawned pool: once its parent dies by SIGKILL (no time to
    terminate the pool), every worker ends within about PARENT_POLL_S, even in the middle
    of a job (a fit's simulations take a minute: such workers once outlived pytest)."""
    import signal
    import subprocess

    script = ("import multiprocessing, os, signal, time; "
              "from vfm_drake.experiments.engine import spawn_pool; "
              "pool = spawn_pool(2, abs, (0,)); pool.map(abs, range(8)); "
              "pool.map_async(time.sleep, [60.0, 60.0], chunksize=1); time.sleep(1.0); "
              "print(*[p.pid for p in multiprocessing.active_children()], flush=True); "
              "os.kill(os.getpid(), signal.SIGKILL)")
    # The workers inherit the pipe: read the line, not to the end.
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                              text=True)
    workers = [int(pid) for pid in parent.stdout.readline().split()]
    assert parent.wait(timeout=120) == -signal.SIGKILL
    parent.stdout.close()
    assert len(workers) == 2
    deadline = time.monotonic() + 10.0
    alive = workers
    while alive and time.monotonic() < deadline:
        time.sleep(0.1)
        alive = [pid for pid in workers if _running(pid)]
    assert alive == []


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False

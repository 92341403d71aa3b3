"""Starting ``vfm-drake`` commands as processes for the benchmarks: the command line,
waiting for a command's ready line, running one to its JSON summary while this process
handles its LCM messages, reaping it, and the CPU time children used."""

from __future__ import annotations

import json
import resource
import subprocess
import sys


def cli_command(*args) -> list[str]:
    """``vfm-drake ARGS`` run by this interpreter."""
    return [sys.executable, "-m", "vfm_drake.cli", *args]


def wait_running(process) -> None:
    """Reads ``process``'s stdout until its ready line (\"... running\"); raises with its
    stderr if it ends first."""
    while "running" not in (line := process.stdout.readline()):
        if not line and process.poll() is not None:
            raise RuntimeError(process.stderr.read())


def reap(process) -> None:
    """Kills ``process`` if it still runs, waits for it and closes its pipes."""
    if process.poll() is None:
        process.kill()
        process.wait()
    process.stdout.close()
    process.stderr.close()


def children_cpu_seconds() -> float:
    """User and system CPU seconds of this process's waited-for children so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_to_summary(args, *, summary: str, lcm, ready: bool = False) -> dict:
    """Runs ``vfm-drake ARGS --json SUMMARY`` to its end while ``lcm`` (a DrakeLcm)
    handles this process's subscriptions; after its ready line if ``ready``. Returns the
    summary it wrote."""
    process = subprocess.Popen(cli_command(*args, "--json", summary), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        if ready:
            wait_running(process)
        while process.poll() is None:
            lcm.HandleSubscriptions(5)
        process.wait(timeout=60)
    finally:
        reap(process)
    with open(summary, encoding="utf-8") as f:
        return json.load(f)

"""The command line fuzzed on demand: N hostile ``vfm-drake`` invocations, and the counts.

    PYTHONPATH=. python scripts/fuzz_cli.py --cases 10000 [--workers 2] [--seed 0]

Each case (tests/fuzz_cases.py: every subcommand's options and every scenario field, from
the parser and the schema) runs in-process in a worker process (``main(argv)``, its stdout
and stderr captured at the file-descriptor level, in its own directory), with a timeout;
a worker that overruns it is killed with its process group and replaced. Every case is
one of:

- clean error: exit status 2 and exactly one line on stderr, "vfm-drake COMMAND: ...";
- accepted: exit status 0;
- traceback: an exception escaped main(), or "Traceback" on stderr;
- hang: no answer within --timeout seconds;
- other: any other exit status, or an error of more than one line.

Accepted runs are also checked for "nan" or "inf" on stdout and in the files they wrote
(JSON parsed strictly); the acceptance (issue 14) is 0 tracebacks, 0 hangs, 0 nan/inf
outputs. The report ends with one example of each kind of failure.
"""

from __future__ import annotations

import argparse
import base64
import collections
import json
import os
import pathlib
import random
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

TESTS = pathlib.Path(__file__).resolve().parent.parent / "tests"
# Cases a worker runs before it is replaced (memory, leftover state).
CASES_PER_WORKER = 300
NAN_OR_INF = re.compile(r"(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])", re.IGNORECASE)


def run_worker() -> None:
    """The worker: reads one JSON case per line on stdin, answers one JSON line."""
    sys.path.insert(0, str(TESTS))
    from vfm_drake.cli import main

    reply = os.fdopen(os.dup(1), "w")
    requests = os.fdopen(os.dup(0), "rb")
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 0)
    os.dup2(devnull, 1)
    video = _make_video(tempfile.mkdtemp(prefix="fuzz-video-"))
    for line in requests:
        case = json.loads(line)
        directory = tempfile.mkdtemp(prefix="fuzz-case-")
        os.symlink(video, os.path.join(directory, "video.avi"))
        for name, data in case["files"].items():
            pathlib.Path(directory, name).write_bytes(base64.b64decode(data))
        answer = _run_case(main, case["argv"], directory)
        shutil.rmtree(directory, ignore_errors=True)
        reply.write(json.dumps(answer) + "\n")
        reply.flush()


def _make_video(directory: str) -> str:
    import cv2
    import numpy as np

    path = os.path.join(directory, "video.avi")
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (64, 48))
    for _ in range(10):
        writer.write(np.full((48, 64, 3), 128, np.uint8))
    writer.release()
    return path


def _run_case(main, argv: list, directory: str) -> dict:
    """``main(argv)`` in ``directory``, fds 1 and 2 captured; what it printed and wrote."""
    out, err = (tempfile.TemporaryFile(dir=directory) for _ in range(2))
    saved = os.dup(1), os.dup(2)
    previous = os.getcwd()
    status, exception = None, None
    os.chdir(directory)
    sys.stdout.flush(), sys.stderr.flush()
    os.dup2(out.fileno(), 1), os.dup2(err.fileno(), 2)
    try:
        status = main(argv)
    except SystemExit as e:
        status = e.code
    except BaseException as e:  # noqa: BLE001 - what the fuzz looks for
        import traceback

        exception = "".join(traceback.format_exception(e))[-3000:]
    finally:
        sys.stdout.flush(), sys.stderr.flush()
        os.dup2(saved[0], 1), os.dup2(saved[1], 2)
        os.close(saved[0]), os.close(saved[1])
        os.chdir(previous)
    texts = []
    for f in (out, err):
        f.seek(0)
        texts.append(f.read().decode("utf-8", "replace"))
        f.close()
    return {"status": status, "exception": exception, "stdout": texts[0][-3000:],
            "stderr": texts[1][-3000:], "nan_files": _nan_files(argv, directory)}


def _nan_files(argv: list, directory: str) -> list:
    """The outputs written that hold nan or inf: a --json that strict parsers refuse, the
    words in a --csv or a calibration --output."""
    found = []
    for flag in ("--json", "--csv", "--output"):
        if flag not in argv or argv.index(flag) + 1 >= len(argv):
            continue
        name = argv[len(argv) - 1 - argv[::-1].index(flag) + 1]  # the last one given
        path = pathlib.Path(directory, name)
        if not name or not path.is_file():
            continue
        text = path.read_text("utf-8", "replace")
        if flag == "--json":
            try:
                json.loads(text, parse_constant=_refuse)
            except ValueError:
                found.append(name)
        elif NAN_OR_INF.search(text):
            found.append(name)
    return found


def _refuse(constant):
    raise ValueError(f"not strict JSON: {constant}")


def classify(case: list, answer: dict | None) -> str:
    if answer is None:
        return "hang"
    if answer["exception"] or "Traceback" in answer["stderr"]:
        return "traceback"
    lines = answer["stderr"].splitlines()
    if "--verbose" in case:  # the parameters may come first; the error is the last line
        lines = lines[-1:]
    if answer["status"] == 2 and len(lines) == 1 and lines[0].startswith("vfm-drake"):
        return "clean error"
    if answer["status"] == 0:
        return "accepted"
    return "other"


class Worker:
    """A worker process in its own process group (its temporary files in ``scratch``),
    restarted when killed or worn."""

    def __init__(self, scratch: str):
        self.process = subprocess.Popen(
            [sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, start_new_session=True,
            env={**os.environ, "TMPDIR": scratch})
        self.cases = 0
        self.started = None

    def send(self, case) -> None:
        files = {k: base64.b64encode(v).decode() for k, v in case.files.items()}
        self.process.stdin.write((json.dumps({"argv": case.argv, "files": files}) + "\n")
                                 .encode())
        self.process.stdin.flush()
        self.started = time.monotonic()

    def kill(self) -> None:
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.process.wait()


def run(cases: int, workers: int, seed: int, timeout: float) -> dict:
    sys.path.insert(0, str(TESTS))
    from fuzz_cases import random_case

    rng = random.Random(seed)
    pending = [random_case(rng) for _ in range(cases)]
    counts, examples, nan_runs = collections.Counter(), {}, []
    by_command = collections.defaultdict(collections.Counter)
    scratch = tempfile.mkdtemp(prefix="vfm-fuzz-")
    pool = [Worker(scratch) for _ in range(workers)]
    busy = {}
    start = time.monotonic()
    done = 0
    while done < cases:
        for worker in pool:
            if worker not in busy and pending:
                busy[worker] = pending.pop()
                worker.send(busy[worker])
        ready, _, _ = select.select([w.process.stdout for w in busy], [], [], 0.5)
        for worker in list(busy):
            answer = None
            if worker.process.stdout in ready:
                line = worker.process.stdout.readline()
                answer = json.loads(line) if line else None
            elif time.monotonic() - worker.started < timeout:
                continue
            case = busy.pop(worker)
            kind = classify(case.argv, answer)
            counts[kind] += 1
            by_command[case.argv[0]][kind] += 1
            if kind == "accepted" and (NAN_OR_INF.search(answer["stdout"])
                                       or answer["nan_files"]):
                nan_runs.append(case.argv)
            if kind not in ("clean error", "accepted"):
                examples.setdefault(kind, (case.argv, answer))
            done += 1
            worker.cases += 1
            if answer is None or worker.cases >= CASES_PER_WORKER:
                worker.kill()
                pool[pool.index(worker)] = Worker(scratch)
            if done % 500 == 0:
                sys.stderr.write(f"{done} cases, {dict(counts)}, "
                                 f"{time.monotonic() - start:.0f} s\n")
    for worker in pool:
        worker.kill()
    shutil.rmtree(scratch, ignore_errors=True)
    return {"cases": cases, "clean_errors": counts["clean error"],
            "accepted": counts["accepted"], "tracebacks": counts["traceback"],
            "hangs": counts["hang"], "other": counts["other"],
            "nan_or_inf_outputs": len(nan_runs), "seconds": round(time.monotonic() - start),
            "by_command": {k: dict(v) for k, v in sorted(by_command.items())},
            "examples": {k: {"argv": v[0], "answer": v[1]} for k, v in examples.items()},
            "nan_examples": nan_runs[:5]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=10000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="seconds a case may take before it counts as a hang")
    parser.add_argument("--json", metavar="FILE", help="write the counts and examples")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        run_worker()
        return 0
    report = run(args.cases, args.workers, args.seed, args.timeout)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps({k: v for k, v in report.items() if "examples" not in k}, indent=1))
    for kind, example in report["examples"].items():
        print(f"{kind}: vfm-drake {' '.join(example['argv'])}\n{json.dumps(example['answer'])}")
    failed = report["tracebacks"] + report["hangs"] + report["nan_or_inf_outputs"]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

"""The one writer of output files, and the check of an output path before a run.

Every file is written atomically: into a temporary file in the target's directory, then
renamed over the target, so a reader never sees half a file and an existing file survives
any failure (the temporary file is removed then, a KeyboardInterrupt included). The final
file's mode is 0644, whatever the umask. JSON is strict (NaN and infinities are null), a
CSV cell of NaN or an infinity is empty.

A table that grows during a long run (a campaign's rows) is a RowLog instead: appended row
by row, each whole and flushed as it comes.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile

from vfm_drake.errors import InputError

FILE_MODE = 0o644


def check_output_path(path: str | None, flag: str) -> None:
    """Raises InputError naming ``flag`` unless ``path`` (None: no output) names a file
    that can be written: not empty, not a directory or a device, not a read-only file, in
    an existing directory where a file can be created (tried). Called before a run, so a
    long run never ends on an unwritable path."""
    if path is None:
        return
    if not path.strip():
        raise InputError(f"{flag} {path!r} is not allowed: must name a file")
    if path.endswith(os.sep) or os.path.isdir(path):
        raise InputError(f"{flag} {path} is a directory: must name a file")
    if os.path.lexists(path) and not os.path.isfile(path):
        raise InputError(f"{flag} {path} is not a regular file: must name a file")
    if os.path.isfile(path) and not os.access(path, os.W_OK):
        raise InputError(f"{flag} {path} is read-only: must be a file that can be written")
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise InputError(f"{flag} {path}: directory {directory} does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=".tmp-", dir=directory)
    except OSError as e:
        raise InputError(f"{flag} {path}: cannot write in {directory} ({e.strerror})") from None
    os.close(fd)
    os.unlink(probe)


def write_bytes(path: str, data: bytes) -> None:
    """Writes ``data`` to ``path`` atomically, mode 0644."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1],
                               dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(path: str, text: str) -> None:
    """Writes ``text`` (UTF-8) to ``path`` atomically, mode 0644."""
    write_bytes(path, text.encode("utf-8"))


def strict_json_value(value):
    """``value`` with NaN and infinities as None (JSON null), numpy scalars and arrays as
    Python numbers and lists, tuples as lists: what strict JSON can hold."""
    if isinstance(value, dict):
        return {key: strict_json_value(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json_value(v) for v in value]
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return strict_json_value(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: str, data) -> None:
    """Writes ``data`` as strict JSON (indented; NaN and infinities as null) atomically."""
    text = json.dumps(strict_json_value(data), indent=2, allow_nan=False)
    write_text(path, text + "\n")


def write_csv(path: str, fields, rows) -> None:
    """Writes ``rows`` (dicts keyed by ``fields``) as a CSV with a header, atomically."""
    write_text(path, csv_text(fields, rows, header=True))


def csv_text(fields, rows, *, header: bool) -> str:
    """``rows`` as CSV lines (with the header line first if asked); NaN and infinities as
    empty cells."""
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=fields)
    if header:
        writer.writeheader()
    writer.writerows({key: "" if isinstance(value, float) and not math.isfinite(value)
                      else value for key, value in row.items()} for row in rows)
    return text.getvalue()


class RowLog:
    """A CSV written as its rows come (a campaign's, as trials finish). The file is created
    (replacing a previous one) only when the first row is ready, so a run stopped before
    its first row leaves the previous file as it was; each row is then one write (the
    header with the first), straight to the kernel, so a stopped or killed run leaves every
    finished row whole. With ``append`` the rows go after the file's (a resumed run; the
    header only if it is empty). Mode 0644. Close it, or use it as a context manager."""

    def __init__(self, path: str, fields, *, append: bool = False):
        self._path, self._fields, self._fd = path, tuple(fields), None
        self._append = append

    def write(self, row: dict) -> None:
        if self._fd is None:
            mode = os.O_APPEND if self._append else os.O_TRUNC
            self._fd = os.open(self._path, os.O_WRONLY | os.O_CREAT | mode | os.O_CLOEXEC,
                               FILE_MODE)
            os.fchmod(self._fd, FILE_MODE)
            header = os.fstat(self._fd).st_size == 0
        else:
            header = False
        data = csv_text(self._fields, [row], header=header).encode("utf-8")
        view = memoryview(data)
        while view:
            view = view[os.write(self._fd, view):]

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

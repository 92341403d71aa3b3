"""The one writer of output files, and the check of an output path before a run.

Every file is written atomically: into a temporary file in the target's directory, then
renamed over the target, so a reader never sees half a file and an existing file survives
any failure (the temporary file is removed then). The final file's mode is 0644.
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
    """Raises InputError naming ``flag`` unless ``path`` (None: no output) is in an existing
    directory. Called before a run, so a long run never ends on an unwritable path."""
    if path is None:
        return
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise InputError(f"{flag} {path}: directory {directory} does not exist")


def write_bytes(path: str, data: bytes) -> None:
    """Writes ``data`` to ``path`` atomically, mode 0644."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1],
                               dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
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
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=fields)
    writer.writeheader()
    writer.writerows(rows)
    write_text(path, text.getvalue())

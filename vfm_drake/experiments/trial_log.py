"""The CSV of a many-trial run (campaign, robustness) as the record a run resumes from.

Each row is written whole and straight to the kernel as its trial finishes
(vfm_drake.io.RowLog) and carries ``settings``, a digest of everything that decides the
trial's result (the scenario, the seed, the command). ``--resume`` reads the rows back,
refuses a file whose rows were made with other settings, and runs only the trials that
have no row, so after any stop (SIGINT, SIGTERM, SIGKILL) no trial is repeated or lost; the
summary is then computed from the rows read back from the CSV, the same whether the run
was interrupted or not (a float is written as its shortest round-tripping repr).
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os

from vfm_drake.errors import InputError

SETTINGS_FIELD = "settings"


def settings_digest(*parts) -> str:
    """A 16-hex-digit digest of ``parts`` (JSON-able: the scenario as a dict, the seed, the
    command's name)."""
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def parse_bool(text: str) -> bool:
    if text not in ("True", "False"):
        raise ValueError(f"{text!r} is not True or False")
    return text == "True"


def parse_float(text: str) -> float:
    """A CSV cell as a float: an empty cell is NaN (vfm_drake.io writes NaN so)."""
    return math.nan if text == "" else float(text)


def read_rows(path: str, fields, types: dict, *, flag: str = "--csv") -> list:
    """The rows of ``path`` typed by ``types`` (field -> parser; float by default).
    InputError naming ``flag`` if its header is not ``fields`` or a row does not parse. A
    last line without its newline (a write cut by SIGKILL) is removed from the file."""
    _drop_partial_line(path)
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            return []
        if tuple(header) != tuple(fields):
            raise InputError(f"{flag} {path} has the columns {','.join(header)[:120]}: must "
                             f"be this command's ({','.join(fields)[:120]}...)")
        rows = []
        for line, cells in enumerate(reader, start=2):
            try:
                if len(cells) != len(fields):
                    raise ValueError(f"{len(cells)} cells, not {len(fields)}")
                rows.append({name: types.get(name, parse_float)(cell)
                             for name, cell in zip(fields, cells)})
            except ValueError as e:
                raise InputError(f"{flag} {path} line {line} is not a whole row ({e}): "
                                 "must be a CSV this command wrote") from None
    return rows


def _drop_partial_line(path: str) -> None:
    """Truncates ``path`` after its last newline."""
    with open(path, "rb+") as f:
        data = f.read()
        end = data.rfind(b"\n") + 1
        if end != len(data):
            f.truncate(end)


def resumed_rows(path: str | None, fields, types: dict, *, settings: str,
                 trials: int) -> list:
    """The rows a resumed run keeps from ``path`` (none if it does not exist). InputError if
    a row was made with other settings, names a trial outside 0..trials-1, or repeats one."""
    if path is None:
        raise InputError("--resume is not allowed without --csv: the run resumes from its "
                         "CSV")
    if not os.path.exists(path):
        return []
    rows = read_rows(path, fields, types)
    other = next((row for row in rows if row[SETTINGS_FIELD] != settings), None)
    if other is not None:
        raise InputError(f"--resume --csv {path} is not allowed: trial {other['trial']} was "
                         f"run with other settings (digest {other[SETTINGS_FIELD]}, these "
                         f"give {settings}: another scenario, seed, object or command); "
                         "name a new file, or drop --resume to replace it")
    seen = set()
    for row in rows:
        if not 0 <= row["trial"] < trials:
            raise InputError(f"--resume --csv {path} is not allowed: it holds trial "
                             f"{row['trial']}, beyond --trials {trials}")
        if row["trial"] in seen:
            raise InputError(f"--resume --csv {path} is not allowed: trial {row['trial']} "
                             "appears twice")
        seen.add(row["trial"])
    return rows

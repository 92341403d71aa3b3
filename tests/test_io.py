"""vfm_drake.io: every output file is whole or absent, mode 0644, and strict JSON."""

import csv
import json
import os
import stat

import numpy as np
import pytest

from vfm_drake import io
from vfm_drake.errors import InputError


def _strict(text):
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_json_is_strict_nan_and_infinities_are_null(tmp_path):
    path = tmp_path / "out.json"
    io.write_json(str(path), {"nan": float("nan"), "inf": [float("inf"), -np.inf],
                              "numpy": np.float64(1.5), "array": np.array([1, 2]),
                              "flag": np.bool_(True), "pose": (1.0, 2.0)})
    assert _strict(path.read_text()) == {"nan": None, "inf": [None, None], "numpy": 1.5,
                                         "array": [1, 2], "flag": True, "pose": [1.0, 2.0]}


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o000])
def test_files_are_mode_0644_whatever_the_umask(tmp_path, umask):
    previous = os.umask(umask)
    try:
        io.write_text(str(tmp_path / "a.txt"), "a\n")
        io.write_bytes(str(tmp_path / "b.bin"), b"\x00")
    finally:
        os.umask(previous)
    for name in ("a.txt", "b.bin"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o644


@pytest.mark.parametrize("failing", ["replace", "chmod"])
def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch,
                                                                  failing):
    path = tmp_path / "result.json"
    path.write_text('{"kept": true}\n')

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.os, failing, fail)
    with pytest.raises(OSError):
        io.write_json(str(path), {"kept": False})
    monkeypatch.undo()
    assert json.loads(path.read_text()) == {"kept": True}
    assert os.listdir(tmp_path) == ["result.json"]


def test_an_interrupted_write_leaves_no_temporary(tmp_path, monkeypatch):
    """Ctrl+C in the middle of a write (a BaseException) cleans up too."""
    real_fdopen = os.fdopen

    class Interrupted:
        def __init__(self, fd, mode):
            self._file = real_fdopen(fd, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self._file.close()

        def write(self, data):
            self._file.write(data[:1])
            raise KeyboardInterrupt

    monkeypatch.setattr(io.os, "fdopen", Interrupted)
    with pytest.raises(KeyboardInterrupt):
        io.write_text(str(tmp_path / "half.txt"), "a long text")
    assert os.listdir(tmp_path) == []


def test_csv_has_a_header_and_one_line_per_row(tmp_path):
    path = tmp_path / "rows.csv"
    io.write_csv(str(path), ("trial", "error_mm"), [{"trial": 0, "error_mm": 1.5},
                                                    {"trial": 1, "error_mm": 0.5}])
    with open(path, newline="") as f:
        assert list(csv.DictReader(f)) == [{"trial": "0", "error_mm": "1.5"},
                                           {"trial": "1", "error_mm": "0.5"}]


def test_an_output_in_a_missing_directory_is_refused_naming_the_flag(tmp_path):
    io.check_output_path(str(tmp_path / "fine.json"), "--json")
    io.check_output_path(None, "--json")
    with pytest.raises(InputError, match="--csv"):
        io.check_output_path(str(tmp_path / "no" / "rows.csv"), "--csv")

"""A scenario file that is not plain YAML is one line naming the file and the line: what
yaml_load_typed alone would take silently (a key twice, a tag) or answer with a parser's
traceback (a tab, a NUL byte, Latin-1 text)."""

import pytest

from vfm_drake.config import load_scenario
from vfm_drake.config.strict_yaml import MAX_BYTES, MAX_NODES
from vfm_drake.errors import InputError

BOMB = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join([f"*{chr(97 + i)}"] * 10) + "]\n"
    for i in range(5))


@pytest.mark.parametrize("data, message", [
    (b"contact: {static_friction: 0.6\n",
     r"is not YAML at line 2, column 1: expected ',' or '}'.*flow mapping started on line 1"),
    (b"contact:\n\tstatic_friction: 0.6\n", r"is not YAML at line 2, column 1: .*'\\t'"),
    (b"contact: {static_friction: 0.6}\n---\ncontact: {static_friction: 0.7}\n",
     r"is not YAML at line 2, column 1: expected a single document in the stream, but "
     r"found another document"),
    (b"contact:\n  static_friction: 0.6\x00\n", r"line 2: character #x0000 is not allowed"),
    (b"object:\n  name: d\xe9sk\n", r"line 2: not UTF-8 text \(byte 0xe9\)"),
    (b"contact: !!python/object/apply:os.system [echo]\n",
     r"line 1, column 10: tag !!python/object/apply:os\.system is not allowed"),
    (b"contact: !Custom {static_friction: 0.6}\n", r"line 1, column 10: tag !Custom"),
    (b"contact:\n  static_friction: 0.6\n  static_friction: 0.7\n",
     r"line 3, column 3: duplicate key 'static_friction' \(first on line 2\)"),
    (b"contact: {}\ncontact: {}\n", r"line 2, column 1: duplicate key 'contact'"),
    (b"a: &a [*a]\n", r"an alias refers to a node that contains it"),
    (BOMB.encode(), rf"nodes \(aliases expanded\) is not allowed: must be at most {MAX_NODES}"),
    (b"[" * 5000 + b"]" * 5000, r"nested too deeply|is not YAML"),
    (b"# " + b"x" * MAX_BYTES + b"\n", rf"must be at most {MAX_BYTES} bytes"),
    (b"contact:\n  static_fricton: 0.6\n",
     r"line 2: contact\.static_fricton is not a field: contact's are grip_force_n, "),
    (b"camera:\n  marker:\n    sise_m: 0.04\n", r"line 3: camera\.marker\.sise_m is not a field"),
    (b"contact: 0.6\n", r"line 1: contact = 0\.6 is not allowed: must be a mapping"),
    (b"contact:\n  static_friction: lots\n",
     r"line 2: contact\.static_friction = 'lots' is not allowed: must be a number"),
    (b"camera:\n  width_px: 12.5\n", r"line 2: camera\.width_px = 12\.5 .*an integer"),
    (b"simulation:\n  fused: 1\n", r"line 2: simulation\.fused = 1 .*true or false"),
    (b"object:\n  outline_m: [[0, 0], [1, a]]\n", r"line 2: object\.outline_m = .*\[x, y\]"),
    (b"[1, 2]\n", r"must be a mapping of sections"),
])
def test_a_file_that_is_not_a_plain_scenario_names_the_file_and_the_line(tmp_path, data,
                                                                         message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(data)
    with pytest.raises(InputError, match=rf"^--scenario {path}.*" + message) as error:
        load_scenario(str(path))
    assert "\n" not in str(error.value)


def test_an_override_is_named_by_its_text():
    with pytest.raises(InputError, match=r"^--scenario-text '\{contact: \{a: 1, a: 2\}\}' "
                                         r"line 1, column 18: duplicate key 'a'"):
        load_scenario(overrides=["{contact: {a: 1, a: 2}}"])


@pytest.mark.parametrize("data", [
    b"",
    b"# only a comment\n",
    b"\xef\xbb\xbfcontact:\n  grip_force_n: 0.6\n",                # a byte-order mark
    b"_grip: &grip {grip_force_n: 0.6}\ncontact:\n  <<: *grip\n",  # Drake's templates
    b"contact:\n  <<: {grip_force_n: 0.5}\n  grip_force_n: 0.6\n",  # a merge, then a key
])
def test_plain_yaml_with_comments_templates_and_merges_is_accepted(tmp_path, data):
    path = tmp_path / "fine.yaml"
    path.write_bytes(data)
    expected = 0.6 if b"0.6" in data else load_scenario().contact.grip_force_n
    assert load_scenario(str(path)).contact.grip_force_n == expected

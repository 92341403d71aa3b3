"""YAML read strictly, before pydrake's yaml_load_typed reads it into the schema.

yaml_load_typed takes any YAML its loader can build: the last of two equal keys silently
wins, any tag (``!!python/...``) becomes a "variant", an anchor may refer to itself, and
its parser's errors say neither the file nor, for a reader error, the line. So a text is
first read here: UTF-8, at most MAX_BYTES, one document of plain YAML (mappings, lists,
scalars; YAML's own tags only), no key twice in a mapping, no alias cycle and at most
MAX_NODES nodes once aliases are expanded. Every failure is one InputError naming where
the text came from (``--scenario FILE``, ``--scenario-text '...'``) and the line.
"""

from __future__ import annotations

import yaml

from vfm_drake.errors import InputError

# A scenario is a few hundred bytes; a 1024-vertex outline about 40 kB (ours: 1 MiB).
MAX_BYTES = 1 << 20
# Nodes once aliases are expanded (a 1024-vertex outline has ~3000).
MAX_NODES = 100_000
_YAML_TAG = "tag:yaml.org,2002:"


class Mapping(dict):
    """A YAML mapping, with ``lines``: the line (1-based) of each of its keys."""

    lines: dict


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader refusing duplicate keys and tags it has no constructor for."""

    def construct_mapping(self, node, deep=False):
        first = {}
        for key_node, _ in node.value:
            if key_node.tag == _YAML_TAG + "merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                if key in first:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r} (first on line {first[key]})",
                        key_node.start_mark)
            except TypeError:  # an unhashable key: SafeLoader says so below
                continue
            first[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


def _construct_map(loader, node):
    data = Mapping()
    yield data
    data.update(loader.construct_mapping(node))
    data.lines = {loader.construct_object(k, deep=True): k.start_mark.line + 1
                  for k, _ in node.value if k.tag != _YAML_TAG + "merge"}


def _refuse_tag(loader, node):
    tag = node.tag.replace(_YAML_TAG, "!!")
    raise yaml.constructor.ConstructorError(
        None, None, f"tag {tag} is not allowed (a scenario is plain YAML: mappings, lists, "
                    "numbers, strings)", node.start_mark)


_StrictLoader.add_constructor(_YAML_TAG + "map", _construct_map)
_StrictLoader.add_constructor(None, _refuse_tag)


def decode(data: bytes, where: str) -> str:
    """``data`` as text; InputError naming ``where`` and the line unless it is UTF-8 (a
    byte-order mark is dropped) of at most MAX_BYTES."""
    if len(data) > MAX_BYTES:
        raise InputError(f"{where}: {len(data)} bytes is not allowed: must be at most "
                         f"{MAX_BYTES} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise InputError(f"{where} line {line}: not UTF-8 text (byte 0x{data[e.start]:02x})"
                         ) from None


def read_file(path: str, where: str) -> str:
    """The text of the file ``path`` (decode's checks); InputError if it cannot be read."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as e:
        raise InputError(f"{where}: cannot be read ({e.strerror})") from None
    return decode(data, where)


def parse(text: str, where: str):
    """The data of ``text`` (Mapping for mappings, so that errors can name a key's line),
    read by the rules of the module docstring; raises InputError naming ``where``."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        raise InputError(f"{where}: must be at most {MAX_BYTES} bytes")
    try:
        data = yaml.load(text, Loader=_StrictLoader)
    except yaml.constructor.ConstructorError as e:  # YAML, but not a scenario's
        raise InputError(f"{where}{_where_in(e.problem_mark)}: {_problem(e)}") from None
    except yaml.MarkedYAMLError as e:  # the scanner's, the parser's, the composer's
        raise InputError(f"{where} is not YAML at{_where_in(e.problem_mark)}: "
                         f"{_problem(e)}") from None
    except yaml.reader.ReaderError as e:
        line = text[:e.position].count("\n") + 1
        raise InputError(f"{where} line {line}: character #x{e.character:04x} is not "
                         "allowed in YAML") from None
    except yaml.YAMLError as e:
        raise InputError(f"{where}: {' '.join(str(e).split())}") from None
    except RecursionError:
        raise InputError(f"{where}: nested too deeply") from None
    _count_nodes(data, where, {}, set())
    return data


def _where_in(mark) -> str:
    return f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""


def _problem(e: yaml.MarkedYAMLError) -> str:
    """The problem in one line, with its context ("while parsing a flow mapping" started
    on line N) when it has one."""
    text = e.problem or e.context or "not YAML"
    if e.context and e.problem and e.problem.startswith("but "):
        text = f"{e.context}, {e.problem}"
    elif e.context and e.problem and e.context_mark:
        text += f" ({e.context} started on line {e.context_mark.line + 1})"
    elif e.context and e.problem:
        text += f" ({e.context})"
    return " ".join(text.split())


def _count_nodes(value, where: str, sizes: dict, open_nodes: set) -> int:
    """The number of nodes of ``value`` with aliases expanded; InputError beyond
    MAX_NODES or for an alias that contains itself."""
    if not isinstance(value, (dict, list)):
        return 1
    key = id(value)
    if key in sizes:
        return sizes[key]
    if key in open_nodes:
        raise InputError(f"{where}: an alias refers to a node that contains it")
    open_nodes.add(key)
    children = value.values() if isinstance(value, dict) else value
    size = 1 + sum(_count_nodes(child, where, sizes, open_nodes) for child in children)
    open_nodes.discard(key)
    if size > MAX_NODES:
        raise InputError(f"{where}: {size} nodes (aliases expanded) is not allowed: must be "
                         f"at most {MAX_NODES}")
    sizes[key] = size
    return size

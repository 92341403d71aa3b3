"""The package's imports run downward only, and none of them makes a cycle.

Every module of vfm_drake is read with ``ast`` (nothing is imported), and every import in
it counts, at any depth: module level, inside functions, under ``if``/``try``. An import
``from a.b import c`` is an import of the module ``a.b.c`` when that is a module of the
package, else of ``a.b``; relative imports are resolved against the importing module.

The rule, by unit (a top-level module such as ``errors`` or ``trial``, or a subpackage such
as ``physics``), with the levels of the layering, lowest first:

    errors, io -> physics -> perception -> config -> lcmtypes -> systems, plants ->
    station -> estimation -> control -> visualization -> trial -> experiments, hardware
    -> calibration -> cli

(a) A module may import modules of its own unit and of any unit on a lower level, never
    of a unit on a higher level. Units that share a level (errors and io; systems and
    plants; experiments and hardware) are peers, not layers: the project's table gives no
    peer a job that builds on the other's, so peers never import each other unless
    ALLOWED_PEER_IMPORTS names the pair (it names none). The package's root
    (``vfm_drake/__init__.py``, the version) and ``vfm_drake.data`` (resources, read with
    importlib.resources) sit below everything and import nothing of the package.
(b) The kernels and the scenario (physics/, perception/, config/) import nothing from
    station/, estimation/, control/, experiments/, hardware/ or cli/ (issue 11; (a)
    implies it, this names it).
(c) The kernels build no systems: physics/ and perception/ import none of Drake's systems,
    geometry, multibody, LCM or visualisation (pydrake.math and pydrake.common are
    plain data and functions).
(d) No cycle among the package's modules. A package's ``__init__`` that re-exports its
    modules is an edge like any other, so a module must import its siblings by their own
    names, not through the package's ``__init__``.

A unit not in the table fails the test: a new package must be given its level here.
"""

import ast
import pathlib

import pytest

import vfm_drake

PACKAGE_DIR = pathlib.Path(vfm_drake.__file__).parent
ROOT = "vfm_drake"

LEVELS = [
    ("__root__", "data"),
    ("errors",),
    ("io",),
    ("physics",),
    ("perception",),
    ("config",),
    ("lcmtypes",),
    ("systems", "plants"),
    ("station",),
    ("estimation",),
    ("control",),
    ("visualization",),
    ("trial",),
    ("experiments", "hardware"),
    ("calibration",),
    ("cli",),
]
LEVEL = {unit: level for level, units in enumerate(LEVELS) for unit in units}
# (importer, imported) peers allowed to import one another: none in the project's table.
ALLOWED_PEER_IMPORTS: set[tuple[str, str]] = set()
KERNELS_AND_SCENARIO = ("physics", "perception", "config")
KERNELS = ("physics", "perception")
SYSTEM_BUILDING_DRAKE = ("pydrake.systems", "pydrake.geometry", "pydrake.multibody",
                         "pydrake.lcm", "pydrake.visualization", "pydrake.all")
UPPER_LAYERS = ("station", "estimation", "control", "experiments", "hardware", "cli")


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE_DIR.rglob("*.py"))}


def unit_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__root__"


def _resolve(importer: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = importer.split(".")
    base = base[:len(base) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_in(source: str, module: str, is_package: bool = False, package: str = ROOT):
    """(line, imported module) for every import of a module of ``package`` (vfm_drake
    unless told) in ``source``, the text of ``module``."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node)
            # vfm_drake's names resolve to the module they are (or are in); another
            # package's keep the name imported, e.g. pydrake.systems.framework.LeafSystem.
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES
                       or not base.startswith(ROOT) else base for alias in node.names]
        else:
            continue
        for target in targets:
            if target == package or target.startswith(package + "."):
                yield node.lineno, target


IMPORTS = {module: sorted(set(imports_in(path.read_text(encoding="utf-8"), module,
                                          path.name == "__init__.py")))
           for module, path in MODULES.items()}


def where(module: str, line: int) -> str:
    return f"{MODULES[module].relative_to(PACKAGE_DIR.parent)}:{line}"


def test_every_unit_has_a_level():
    missing = sorted({unit_of(m) for m in MODULES} - set(LEVEL))
    assert not missing, f"units with no level in tests/test_layering.py: {missing}"


def test_imports_run_downward_only():
    offences = []
    for module, imports in IMPORTS.items():
        unit = unit_of(module)
        for line, target in imports:
            other = unit_of(target)
            if other == unit:
                continue
            if LEVEL[other] > LEVEL[unit]:
                offences.append(f"{where(module, line)} imports {target}: {unit} (level "
                                f"{LEVEL[unit]}) may not import {other} (level "
                                f"{LEVEL[other]}, above it)")
            elif LEVEL[other] == LEVEL[unit] and (unit, other) not in ALLOWED_PEER_IMPORTS:
                offences.append(f"{where(module, line)} imports {target}: {unit} and "
                                f"{other} are peers on level {LEVEL[unit]}")
    assert not offences, "imports that do not run downward:\n" + "\n".join(offences)


@pytest.mark.parametrize("unit", KERNELS_AND_SCENARIO)
def test_kernels_and_scenario_import_no_upper_layer(unit):
    offences = [f"{where(module, line)} imports {target}"
                for module, imports in IMPORTS.items() if unit_of(module) == unit
                for line, target in imports if unit_of(target) in UPPER_LAYERS]
    assert not offences, (f"{unit}/ must import nothing from "
                          f"{', '.join(UPPER_LAYERS)}:\n" + "\n".join(offences))


@pytest.mark.parametrize("unit", KERNELS)
def test_kernels_build_no_systems(unit):
    offences = [f"{where(module, line)} imports {target}"
                for module, path in MODULES.items() if unit_of(module) == unit
                for line, target in imports_in(path.read_text(encoding="utf-8"), module,
                                               path.name == "__init__.py", package="pydrake")
                if target.startswith(SYSTEM_BUILDING_DRAKE)]
    assert not offences, f"{unit}/ holds kernels only:\n" + "\n".join(offences)


def find_cycle():
    """One import cycle as a list of (module, line, imported module), or None."""
    graph = {m: [(line, t) for line, t in imports if t in MODULES and t != m]
             for m, imports in IMPORTS.items()}
    state = dict.fromkeys(graph, 0)  # 0 unseen, 1 on the current path, 2 done
    path: list = []

    def visit(module):
        state[module] = 1
        for line, target in graph[module]:
            path.append((module, line, target))
            if state[target] == 1:
                start = next(i for i, (m, _, _) in enumerate(path) if m == target)
                return path[start:]
            if state[target] == 0:
                cycle = visit(target)
                if cycle:
                    return cycle
            path.pop()
        state[module] = 2
        return None

    for module in graph:
        if state[module] == 0:
            cycle = visit(module)
            if cycle:
                return cycle
    return None


def test_no_import_cycles():
    cycle = find_cycle()
    assert cycle is None, "an import cycle:\n" + "\n".join(
        f"{where(module, line)} imports {target}" for module, line, target in cycle)


def test_the_walker_sees_nested_and_relative_imports():
    """The walker is only as good as what it finds: imports inside functions and under
    ``if``, relative ones, and ``from package import module`` are all edges."""
    source = (
        "import math\n"
        "from .objects import get_object\n"
        "from . import checks\n"
        "def f():\n"
        "    if True:\n"
        "        from vfm_drake.perception import marker\n"
        "        import vfm_drake.station.simulation\n"
        "from vfm_drake.errors import InputError\n")
    found = sorted(imports_in(source, "vfm_drake.config.example"))
    assert found == [(2, "vfm_drake.config.objects"), (3, "vfm_drake.config.checks"),
                     (6, "vfm_drake.perception.marker"),
                     (7, "vfm_drake.station.simulation"), (8, "vfm_drake.errors")]
    assert [t for _, t in imports_in("from .lcmt_vfm_status import lcmt_vfm_status\n",
                                     "vfm_drake.lcmtypes", is_package=True)] == [
        "vfm_drake.lcmtypes.lcmt_vfm_status"]
    assert [t for _, t in imports_in("from pydrake import systems\n", "vfm_drake.physics.x",
                                     package="pydrake")] == ["pydrake.systems"]

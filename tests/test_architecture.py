"""The package's architecture: what ``import exu_bicycle`` loads, where Exudyn and matplotlib
come in, and that data flows one way between the parts.

The parts in :data:`LAYERS` are ordered from upstream (the scenario schema) to downstream (the
command line): a module may import only modules of its own part or of a part before it. Every
import is checked, inside functions too (a lazy import is still a dependency: a cycle hidden in a
function is still a cycle), except type-only imports under ``if TYPE_CHECKING:`` and the short
list of facades in :data:`FACADES`, each with its reason.
"""
import ast
import functools
import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "exu_bicycle"

#: the parts of the package, upstream first; a module is in the part that is the longest prefix
#: of its name (the last, the package itself, holds only exu_bicycle/__init__.py)
LAYERS = [
    "exu_bicycle._version",
    "exu_bicycle.errors",
    "exu_bicycle.program",
    "exu_bicycle.files",
    "exu_bicycle.mathops",
    "exu_bicycle.hermite",
    "exu_bicycle.tyre_files",
    "exu_bicycle.schema",
    "exu_bicycle.manoeuvres",
    "exu_bicycle.parameters",
    "exu_bicycle.geometry",
    "exu_bicycle.scenario",
    "exu_bicycle.physics",
    # the pure linear bicycle (stability derivatives, state matrices, K): a model of the car,
    # not a response; the metrics (the theory's K beside the fitted one) and the step schedule
    # (the car's time scales) build on it, so it sits upstream of them and of the rest of theory
    "exu_bicycle.theory.bicycle",
    "exu_bicycle.result",
    "exu_bicycle.analysis",
    "exu_bicycle.schedule",
    "exu_bicycle.model",
    "exu_bicycle.simulate",
    "exu_bicycle.theory",
    "exu_bicycle.linearisation",
    "exu_bicycle.export",
    # fitting a car to a log: the theory's and the multibody model's predictions of the log
    # (read by export.log_file), least squares; the command and its figures build on it
    "exu_bicycle.fit",
    "exu_bicycle.plotting",
    "exu_bicycle.sweeps",
    "exu_bicycle.study",
    "exu_bicycle.cli",
    "exu_bicycle.__main__",
    "exu_bicycle",  # the public API gathers the parts
]

FACADES = {
    ("exu_bicycle.result", "exu_bicycle.export.tables"):
        "Result.to_csv: the data object's convenience method, the writer is downstream",
    ("exu_bicycle.result", "exu_bicycle.export.adams"):
        "Result.to_adams: as to_csv",
    ("exu_bicycle.result", "exu_bicycle.analysis.manoeuvre_metrics"):
        "Result.summary: the public API's headline numbers, the metrics are downstream",
}
"""(importer, imported) pairs that run against :data:`LAYERS` on purpose, inside a function:
a method of an upstream data object that hands its work to the downstream part that does it.
(The CLI's lazy command imports, for a fast ``--help``, and ``exu_bicycle.sweep`` /
``read_sweep`` in the package's ``__init__`` import upstream: no facade needed.)"""

SUBPACKAGES = ["manoeuvres", "physics", "theory", "analysis", "sweeps", "study", "export",
               "plotting", "fit"]


def _fresh(code: str) -> str:
    """Run ``code`` in a fresh interpreter at the project root; its stdout."""
    process = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                             text=True, timeout=300)
    assert process.returncode == 0, process.stderr
    return process.stdout


def _loaded(code: str, modules=("exudyn", "matplotlib")) -> list[str]:
    """Which of ``modules`` are in sys.modules after ``code`` ran in a fresh interpreter."""
    out = _fresh(f"{code}\nimport json, sys\n"
                 f"print(json.dumps([m for m in {list(modules)!r} if m in sys.modules]))")
    return json.loads(out.strip().splitlines()[-1])


def test_import_exu_bicycle_loads_neither_exudyn_nor_matplotlib():
    assert _loaded("import exu_bicycle\nexu_bicycle.Scenario()") == []


def test_the_linear_command_runs_without_exudyn(tmp_path):
    scenario = str(ROOT / "scenarios" / "critical.toml")
    code = ("from exu_bicycle.cli import main\n"
            f"assert main(['linear', {scenario!r}, '--out', {str(tmp_path)!r}]) == 0")
    assert "exudyn" not in _loaded(code)
    assert (tmp_path / "critical_derivation.csv").exists()


def test_the_run_command_imports_only_what_it_uses(tmp_path):
    """``run`` (the start-up cost every script pays) loads Exudyn and numpy, not scipy (1 s of
    import for the Hermite output grid before), matplotlib or the sweeps' process pools."""
    scenario = str(ROOT / "scenarios" / "critical.toml")
    code = ("from exu_bicycle.cli import main\n"
            f"assert main(['run', {scenario!r}, '--out', {str(tmp_path)!r}]) == 0")
    heavy = ("scipy", "matplotlib", "multiprocessing", "concurrent.futures.process", "tqdm")
    assert _loaded(code, ("exudyn", *heavy)) == ["exudyn"]
    assert (tmp_path / "critical.csv").exists()


def _python_files():
    return sorted(PACKAGE.rglob("*.py"))


@functools.cache
def _tree(path: pathlib.Path) -> ast.Module:
    """The module's syntax tree, parsed once for the checks that walk every module (read only)."""
    return ast.parse(path.read_text(encoding="utf-8"))


def test_no_library_module_sets_a_matplotlib_backend():
    offenders = []
    for path in _python_files():
        for node in ast.walk(_tree(path)):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("use", "switch_backend")):
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert offenders == []


@pytest.mark.parametrize("name", SUBPACKAGES + ["cli"])
def test_each_part_imports_alone(name):
    _fresh(f"import exu_bicycle.{name}")


def _module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(node) -> bool:
    """``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``): imports for annotations only."""
    test = node.test
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"))


def _package_imports(path: pathlib.Path, inside_functions: bool = True,
                     source: str | None = None) -> list[tuple[int, str]]:
    """(line, absolute module) of the package imports of a module: every import statement
    (inside functions too unless ``inside_functions`` is false), not those under
    ``if TYPE_CHECKING:``. ``from . import x`` of a module x counts as importing x (its parent
    package is imported first whatever the statement says). ``source``: the text (default: the
    file's)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(nodes):
        for node in nodes:
            if isinstance(node, ast.If) and _is_type_checking(node):
                visit(node.orelse)
                continue
            if not inside_functions and isinstance(
                    node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                continue
            if isinstance(node, ast.Import):
                found.extend((node.lineno, alias.name) for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                submodules = []
                for alias in node.names:  # "from . import x" imports the module x
                    target = PACKAGE.parent / f"{module}.{alias.name}".replace(".", "/")
                    if target.is_dir() or target.with_suffix(".py").exists():
                        submodules.append(f"{module}.{alias.name}")
                if len(submodules) < len(node.names):  # a name of the module itself
                    found.append((node.lineno, module))
                found.extend((node.lineno, sub) for sub in submodules)
            visit(ast.iter_child_nodes(node))
    visit((_tree(path) if source is None else ast.parse(source)).body)
    return [(line, module) for line, module in found
            if module == "exu_bicycle" or module.startswith("exu_bicycle.")]


def _layer(module: str) -> int:
    best = max((part for part in LAYERS
                if module == part or (part != "exu_bicycle" and module.startswith(part + "."))),
               key=len, default=None)
    assert best is not None, f"{module} is in no part of LAYERS: place it there"
    return LAYERS.index(best)


def _upstream_imports(inside_functions: bool = True) -> list[str]:
    upstream = []
    for path in _python_files():
        importer = _module_name(path)
        for line, module in _package_imports(path, inside_functions):
            if _layer(module) > _layer(importer) and (importer, module) not in FACADES:
                upstream.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    return upstream


def test_data_flows_one_way_between_the_parts():
    """No module imports one downstream of it, at import time or inside a function (the
    facades aside)."""
    assert _upstream_imports() == []


def test_each_facade_is_one_still():
    """Every allowed facade is an import the tree still has (the list does not go stale)."""
    present = {(_module_name(path), module) for path in _python_files()
               for _, module in _package_imports(path)}
    assert set(FACADES) <= present


def test_the_check_reads_imports_inside_functions_and_skips_type_checking():
    """The checker itself: a function-level upward import is found, a type-only one is not, and
    ``from . import x`` is the module x."""
    source = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..cli import main\n"
              "from . import base\n\ndef f():\n    from ..plotting import save\n")
    found = [module for _, module in _package_imports(PACKAGE / "manoeuvres" / "probe.py",
                                                      source=source)]
    assert found == ["exu_bicycle.manoeuvres.base", "exu_bicycle.plotting"]


def test_every_module_is_in_a_part():
    for path in _python_files():
        _layer(_module_name(path))


def _shape_tests(path: pathlib.Path) -> list[int]:
    """Lines of ``path`` that compare a manoeuvre's shape word: ``x.SHAPE`` or ``x.shape``, or a
    name assigned from one, on a side of ``==``, ``!=``, ``in``, ``not in``."""
    tree = _tree(path)

    def is_shape(node) -> bool:
        return isinstance(node, ast.Attribute) and node.attr in ("SHAPE", "shape")
    words = set()  # names that hold a shape word (x = steer.SHAPE; a, x = ..., steer.SHAPE)
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            for target in node.targets:
                pairs = ([(target, node.value)] if not isinstance(target, ast.Tuple) else
                         zip(target.elts, getattr(node.value, "elts", [])))
                words |= {t.id for t, v in pairs if isinstance(t, ast.Name) and is_shape(v)}
    return [node.lineno for node in ast.walk(tree) if isinstance(node, ast.Compare)
            and any(is_shape(side) or (isinstance(side, ast.Name) and side.id in words)
                    for side in [node.left, *node.comparators])]


def test_no_part_asks_which_manoeuvre_it_has():
    """Outside the manoeuvres' own package nothing branches on the shape word: what differs
    between manoeuvres is registered by class in the part that knows it."""
    found = [f"{path.relative_to(ROOT)}:{line}" for path in _python_files()
             if "manoeuvres" not in path.relative_to(PACKAGE).parts[:1]
             for line in _shape_tests(path)]
    assert found == []


MAX_MODULE_LINES = 400
MAX_SOLVER_FUNCTION_LINES = 60


def test_no_module_is_over_400_lines():
    """Small modules with one concern each: none of the package is over 400 lines."""
    long = [f"{path.relative_to(ROOT)}: {count} lines" for path in _python_files()
            if (count := len(path.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES]
    assert long == []


def test_no_function_of_the_model_or_the_schedule_is_over_60_lines():
    """The model's build and solves and the step schedule read as small functions (the
    scheduled solve was one 140-line function with a nested retry loop)."""
    paths = sorted((PACKAGE / "model").glob("*.py")) + [PACKAGE / "schedule.py"]
    long = []
    for path in paths:
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_SOLVER_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {length}")
    assert long == []


BUILDERS = ["exu_bicycle/model/build.py", "exu_bicycle/model/lag.py", "exu_bicycle/model/one_body.py"]
"""The only modules that create Exudyn items (``mbs.Add...``, ``mbs.Create...``): the
three-block model, its tyre lag rotors (called by the builder) and the one-body formulation."""


def test_only_the_build_modules_create_exudyn_items():
    creators = set()
    for path in _python_files():
        for node in ast.walk(_tree(path)):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("AddObject", "AddNode", "AddMarker", "AddLoad",
                                           "AddSensor", "CreateRigidBody", "CreateGround")):
                creators.add(str(path.relative_to(ROOT)))
    assert sorted(creators) == BUILDERS

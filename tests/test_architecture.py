"""The package's architecture: what ``import exu_bicycle`` loads, where Exudyn and matplotlib
come in, and that data flows one way between the parts.

The parts in :data:`LAYERS` are ordered from upstream (the scenario schema) to downstream (the
command line): a module may import, at import time, only modules of its own part or of a part
before it. Imports inside functions (a manoeuvre asking for its theory, the CLI loading a
command's modules) are not import-time dependencies and are not checked here.
"""
import ast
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
    "exu_bicycle.result",
    "exu_bicycle.analysis",
    "exu_bicycle.schedule",
    "exu_bicycle.model",
    "exu_bicycle.simulate",
    "exu_bicycle.theory",
    "exu_bicycle.linearisation",
    "exu_bicycle.export",
    "exu_bicycle.plotting",
    "exu_bicycle.sweeps",
    "exu_bicycle.study",
    "exu_bicycle.cli",
    "exu_bicycle.__main__",
    "exu_bicycle",  # the public API gathers the parts
]

SUBPACKAGES = ["manoeuvres", "physics", "theory", "analysis", "sweeps", "study", "export",
               "plotting"]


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


def test_no_library_module_sets_a_matplotlib_backend():
    offenders = []
    for path in _python_files():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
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


def _import_time_imports(path: pathlib.Path) -> list[tuple[int, str]]:
    """(line, absolute module) of the package imports a module runs when it is imported:
    statements outside functions (those in classes, ifs and trys run too)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(nodes):
        for node in nodes:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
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
                found.append((node.lineno, module))
                # "from . import x" imports the module x (a file or a folder)
                for alias in node.names:
                    target = PACKAGE.parent / f"{module}.{alias.name}".replace(".", "/")
                    if target.is_dir() or target.with_suffix(".py").exists():
                        found.append((node.lineno, f"{module}.{alias.name}"))
            visit(ast.iter_child_nodes(node))
    visit(ast.parse(path.read_text(encoding="utf-8")).body)
    return [(line, module) for line, module in found
            if module == "exu_bicycle" or module.startswith("exu_bicycle.")]


def _layer(module: str) -> int:
    best = max((part for part in LAYERS
                if module == part or (part != "exu_bicycle" and module.startswith(part + "."))),
               key=len, default=None)
    assert best is not None, f"{module} is in no part of LAYERS: place it there"
    return LAYERS.index(best)


def test_data_flows_one_way_between_the_parts():
    upstream = []
    for path in _python_files():
        importer = _module_name(path)
        for line, module in _import_time_imports(path):
            if _layer(module) > _layer(importer):
                upstream.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert upstream == []


def test_every_module_is_in_a_part():
    for path in _python_files():
        _layer(_module_name(path))


BUILDERS = ["exu_bicycle/model/build.py", "exu_bicycle/model/one_body.py"]
"""The only modules that create Exudyn items (``mbs.Add...``, ``mbs.Create...``): the
three-block model and the one-body formulation."""


def test_only_the_build_modules_create_exudyn_items():
    creators = set()
    for path in _python_files():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("AddObject", "AddNode", "AddMarker", "AddLoad",
                                           "AddSensor", "CreateRigidBody", "CreateGround")):
                creators.add(str(path.relative_to(ROOT)))
    assert sorted(creators) == BUILDERS

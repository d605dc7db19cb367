"""Shared fixtures: the study's scenario files, the project root, a solver made to fail, the
command in a subprocess or in this process, the rows of a CSV with ``#`` metadata lines, a bad
manoeuvre file's one-line error, the whole study's report; the ``mpi`` and ``dask`` markers skip
where those extras are missing."""
import contextlib
import csv
import importlib
import importlib.util
import io
import os
import pathlib
import shutil
import subprocess
import sys
import warnings

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

def run_command(*args, cwd=ROOT, timeout=300):
    """``python -m exu_bicycle ARGS`` in a subprocess (text output captured, ``timeout`` [s])."""
    return subprocess.run([sys.executable, "-m", "exu_bicycle", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


def main_in_process(*args):
    """The command in this process for a fixture wider than a test (no ``capfd``): ``main(ARGS)``
    returned as :func:`run_command` returns it, its output as Python printed it (Exudyn's own,
    at the file descriptor, goes to the test's capture)."""
    from exu_bicycle.cli import main
    argv = [str(a) for a in args]
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return subprocess.CompletedProcess(["exu-bicycle", *argv], code, stdout.getvalue(),
                                       stderr.getvalue())


@pytest.fixture
def cli(capfd):
    """The command in this process: ``cli(*ARGS, cwd=ROOT)`` is ``main(ARGS)`` run in ``cwd``,
    returned as ``run_command`` returns it (a ``subprocess.CompletedProcess``: exit code,
    stdout, stderr). Output is captured at the file descriptors (Exudyn's own output included),
    warnings are printed to stderr under the interpreter's default filters, argparse's exit is
    its exit code, an exception propagates (it would be a traceback in a subprocess). For the
    tests that need no process of their own: no interpreter start, no imports again."""
    from exu_bicycle.cli import main

    def show(message, category, filename, lineno, file=None, line=None):
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))

    def call(*args, cwd=ROOT):
        argv = [str(a) for a in args]
        capfd.readouterr()  # what the test printed before
        here = os.getcwd()
        os.chdir(cwd)
        try:
            with warnings.catch_warnings():
                warnings.resetwarnings()  # the interpreter's defaults (python -W not given)
                for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning,
                                 ResourceWarning):
                    warnings.simplefilter("ignore", category)
                warnings.showwarning = show
                try:
                    code = main(argv)
                except SystemExit as exit:  # argparse: usage and message on stderr
                    code = exit.code if isinstance(exit.code, int) else int(exit.code is not None)
        finally:
            os.chdir(here)
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess(["exu-bicycle", *argv], code, out, err)
    return call


def csv_rows(path):
    """The rows of a CSV written by the package (its ``#`` metadata lines skipped) as dicts."""
    with open(path, newline="") as stream:
        return list(csv.DictReader(line for line in stream if not line.startswith("#")))


def assert_bad_manoeuvre_file(tmp_path, shape: str, name: str, text: str, where: str) -> None:
    """A scenario whose ``steer.file`` (``name``, holding ``text``) is bad: loading it is one
    line naming steer.file, the file and ``where`` (its line); ``run`` exits 2 writing nothing."""
    from exu_bicycle import ScenarioError, load_scenario
    from exu_bicycle.cli import main
    (tmp_path / name).write_text(text)
    scenario = tmp_path / "bad.toml"
    scenario.write_text(f'[steer]\nshape = "{shape}"\nfile = "{name}"\n')
    with pytest.raises(ScenarioError) as caught:
        load_scenario(scenario)
    message = str(caught.value)
    assert "steer.file" in message and str(tmp_path / name) in message and where in message
    assert "\n" not in message
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


#: the study's three CoG positions: file stem -> a [m]
STUDY = {"critical": 1.15, "under": 0.89, "over": 1.27}


@pytest.fixture(scope="session")
def study_report(tmp_path_factory):
    """The whole study as ``make study`` writes it: ``report`` of the three cars with the CoG
    sweep, once a session: (the command's exit code and output as a
    ``subprocess.CompletedProcess``, its output directory). The one report whose animations are
    drawn; the tests that read its files share it. The command runs in this process (``main``,
    as :func:`cli`; ~28 s of CPU): what is tested is the report, not the interpreter's start."""
    out = tmp_path_factory.mktemp("study_report")
    cars = [SCENARIOS / f"{name}.toml" for name in ("critical", "under", "over")]
    return main_in_process("report", *cars, "--sweep", SCENARIOS / "sweeps" / "cog.toml",
                           "--out", out), out


@pytest.fixture
def animations_not_drawn(monkeypatch):
    """The report's animations named and linked but not drawn (the GIF renderer replaced by one
    that returns the path it was given), for tests that read the report's text; the animations
    themselves are drawn by :func:`study_report` and the tests of test_animation.py."""
    from exu_bicycle.plotting import animation
    monkeypatch.setattr(animation, "write_animation",
                        lambda result, path, *args, **kwargs: ([pathlib.Path(path)], None))


@pytest.fixture
def figures_not_rendered(monkeypatch):
    """The commands' figures built (every artist and text as the command makes them) but not
    rendered: ``plotting.save`` writes each as an empty file through the same atomic writer.
    For tests that read the words and the files a command leaves; the figures themselves are
    rendered by :func:`study_report`, the command tests and the figure tests."""
    not_rendered(monkeypatch)


def not_rendered(monkeypatch) -> None:
    """:func:`figures_not_rendered` on ``monkeypatch`` (or a ``monkeypatch.context()``, for
    one step of a test)."""
    from matplotlib.figure import Figure
    monkeypatch.setattr(Figure, "savefig", lambda figure, target, **kwargs: None)


#: bad scenario files: case -> (TOML text, the key (or word) the one-line error must name)
BAD_SCENARIOS = {
    "unknown key": ('[vehicle]\nmas = 1.0\n', "vehicle.mas"),
    "unknown table": ('[vehicel]\nmass = 1.0\n', "vehicel"),
    "unknown top key": ('nmae = "x"\n', "nmae"),
    "negative mass": ('[vehicle]\nmass = -906.0\n', "vehicle.mass"),
    "zero inertia": ('[vehicle]\nyaw_inertia = 0\n', "vehicle.yaw_inertia"),
    "CoG behind the rear axle": ('[vehicle]\ncog_to_front_axle = 2.6\n', "vehicle.cog_to_front_axle"),
    "CoG on the front axle": ('[vehicle]\ncog_to_front_axle = 0.0\n', "vehicle.cog_to_front_axle"),
    "string for a number": ('[vehicle]\nmass = "heavy"\n', "vehicle.mass"),
    "bool for a number": ('[steer]\nangle_deg = true\n', "steer.angle_deg"),
    "NaN": ('[speed]\ninitial = nan\n', "speed.initial"),
    "infinity": ('[tyres]\ncornering_stiffness_front_N_per_deg = inf\n',
                 "tyres.cornering_stiffness_front_N_per_deg"),
    "SAE-signed stiffness": ('[tyres]\ncornering_stiffness_rear_N_per_deg = -890\n',
                             "tyres.cornering_stiffness_rear_N_per_deg"),
    "zero output step": ('[simulation]\noutput_step = 0.0\n', "simulation.output_step"),
    "end time not a whole number of steps": ('[simulation]\noutput_step = 0.03\n',
                                             "simulation.output_step"),
    "unknown speed mode": ('[speed]\nmode = "cruise"\n', "speed.mode"),
    "unknown tyre model": ('[tyres]\nmodel = "pacejka"\n', "tyres.model"),
    "steer after the end": ('[steer]\nstart = 8.0\n', "steer.start"),
    "table given as value": ('vehicle = 3\n', "vehicle"),
    "bad name": ('name = "../etc"\n', "name"),
    "broken TOML": ('[vehicle\nmass = 1\n', "TOML"),
}

#: the cases the issue lists, run again through the command line (exit 2, nothing written)
CLI_CASES = ("unknown key", "negative mass", "CoG behind the rear axle", "string for a number",
             "NaN", "zero output step", "broken TOML")


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(params=sorted(STUDY))
def study_file(request):
    """Each of the study's scenario files."""
    return SCENARIOS / f"{request.param}.toml"


@pytest.fixture
def failing_solver(monkeypatch):
    """Make the real solver fail at the steer: two Newton iterations, no step halving.

    Wraps the model builder (``exu_bicycle.model.build_model``, which ``simulate`` looks up
    when it runs) for the test's duration; runs of the study's drive scenarios then stop at
    t = 2.01 s with the history to 2.00 s.
    """
    model_module = importlib.import_module("exu_bicycle.model")
    build = model_module.build_model

    def build_failing(scenario):
        model = build(scenario)
        model.settings.timeIntegration.adaptiveStep = False
        model.settings.timeIntegration.newton.maxIterations = 2
        return model

    monkeypatch.setattr(model_module, "build_model", build_failing)


def mpiexec() -> str | None:
    """The ``mpiexec`` beside this Python (the mpich wheel of the [mpi] extra) or on PATH."""
    return shutil.which("mpiexec", path=os.path.dirname(sys.executable)) or shutil.which("mpiexec")


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def _missing(marker: str) -> str | None:
    """Why a test with ``marker`` cannot run here (None: it can)."""
    if marker == "mpi" and not (mpiexec() and _installed("mpi4py")):
        return "needs mpiexec and mpi4py: pip install 'exu_bicycle[mpi]'"
    if marker == "dask" and not _installed("distributed"):
        return "needs dask distributed: pip install 'exu_bicycle[dask]'"
    return None


def pytest_runtest_setup(item):
    for marker in ("mpi", "dask"):
        if item.get_closest_marker(marker) is not None and _missing(marker):
            pytest.skip(_missing(marker))


@pytest.fixture
def disk_full_at_tab(monkeypatch):
    """A switch: ``disk_full_at_tab(True)`` makes the atomic writer's rename fail with ENOSPC for
    a ``.tab`` target (the disk fills up between a run's CSV and its ADAMS file);
    ``disk_full_at_tab(False)`` undoes it."""
    from exu_bicycle.export import atomic
    real_replace = os.replace

    def full_at_the_tab(source, target):
        if str(target).endswith(".tab"):
            raise OSError(28, "No space left on device")
        return real_replace(source, target)

    def switch(on: bool = True):
        monkeypatch.setattr(atomic.os, "replace", full_at_the_tab if on else real_replace)
    return switch

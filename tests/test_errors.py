"""Bad input of every kind is an InputError (one line, exit 2); a ScenarioError only where the
scenario is what is wrong."""
import pathlib
import sys

import pytest

import exu_bicycle
from exu_bicycle.errors import (
    InputError,
    MissingExtraError,
    OptionError,
    OutputError,
    ScenarioError,
    SweepDefinitionError,
    SweepFileError,
    cause_of,
)

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def test_every_input_error_is_one_line_naming_key_and_value():
    for kind in (ScenarioError, OptionError, MissingExtraError, SweepDefinitionError,
                 SweepFileError):
        error = kind("expected a worker count >= 1", key="--workers", value=0)
        assert isinstance(error, InputError) and isinstance(error, ValueError)
        assert str(error) == "--workers = 0: expected a worker count >= 1"
        sourced = error.with_source("sweep.toml")
        assert type(sourced) is kind and str(sourced) == f"sweep.toml: {error}"
    output = OutputError("out/a.csv", "No space left on device", 28)
    assert isinstance(output, InputError) and not isinstance(output, ScenarioError)
    assert str(output) == "cannot write out/a.csv: No space left on device"
    assert exu_bicycle.InputError is InputError and exu_bicycle.ScenarioError is ScenarioError


def test_errors_pickle_as_they_are():  # a worker process hands them back to the sweep
    import pickle
    for error in (ScenarioError("expected a table", key="vehicle", value=3, source="a.toml"),
                  OutputError("b.csv", "Is a directory", 21)):
        again = pickle.loads(pickle.dumps(error))
        assert type(again) is type(error) and str(again) == str(error)


def test_the_output_directory_is_an_option_not_a_scenario(tmp_path):
    from exu_bicycle.cli.common import check_output_directory
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OptionError, match="--out") as caught:
        check_output_directory(blocker / "out")
    assert not isinstance(caught.value, ScenarioError)


def test_a_missing_extra_is_named_as_such(monkeypatch):
    from exu_bicycle.sweeps.executors import open_engine
    monkeypatch.setitem(sys.modules, "mpi4py", None)  # import mpi4py now raises ImportError
    with pytest.raises(MissingExtraError, match=r"exu_bicycle\[mpi\]") as caught:
        with open_engine("mpi"):
            pass
    assert not isinstance(caught.value, ScenarioError)


def test_sweep_definitions_and_sweep_files_are_not_scenarios(tmp_path):
    from exu_bicycle.sweeps.grid import load_sweep, parse_vary
    from exu_bicycle.sweeps.store import read_sweep
    with pytest.raises(SweepDefinitionError, match="no such sweep file"):
        load_sweep(tmp_path / "missing.toml")
    with pytest.raises(SweepDefinitionError, match="--vary"):
        parse_vary("vehicle.mass=1:2:0")
    not_a_sweep = tmp_path / "s.csv"
    not_a_sweep.write_text("a,b\n1,2\n")
    with pytest.raises(SweepFileError, match="not a sweep file"):
        read_sweep(not_a_sweep)


def test_cause_of_walks_the_chain():
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise SystemError("the solver was interrupted")  # noqa: B904  (the context is under test)
    except SystemError as error:
        assert isinstance(cause_of(error, KeyboardInterrupt), KeyboardInterrupt)
        assert cause_of(error, ValueError) is None

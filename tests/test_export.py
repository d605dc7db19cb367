"""CSV and ADAMS-style result files: layout and round trips through the project's readers."""
import re

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import read_adams, read_csv
from exu_bicycle.errors import OutputError
from exu_bicycle.export.adams import ADAMS_NAMES
from tests.conftest import SCENARIOS


@pytest.fixture(scope="module")
def result():
    return exu_bicycle.simulate(exu_bicycle.load_scenario(SCENARIOS / "under.toml",
                                                          {"simulation.end_time": 3.0}))


def test_csv_round_trip_is_exact(result, tmp_path):
    path = result.to_csv(tmp_path / "under.csv")
    back = read_csv(path)
    assert list(back.columns) == list(result.columns)
    for name in result.columns:
        np.testing.assert_array_equal(back[name], result[name])
    assert back.scenario == result.scenario
    assert back.info["source"] == "multibody"
    assert back.info["exudyn_version"] == result.info["exudyn_version"]


def test_csv_layout(result, tmp_path):
    lines = result.to_csv(tmp_path / "under.csv").read_text().splitlines()
    meta = [line for line in lines if line.startswith("#")]
    body = [line for line in lines if not line.startswith("#")]
    assert lines[: len(meta)] == meta  # metadata first
    assert body[0].split(",") == list(exu_bicycle.COLUMNS)
    assert len(body) == 1 + 301
    assert all(len(row.split(",")) == len(exu_bicycle.COLUMNS) for row in body[1:])


def test_adams_round_trip_to_six_digits(result, tmp_path):
    path = result.to_adams(tmp_path / "under.tab")
    columns, header = read_adams(path)
    assert list(columns) == list(result.columns)
    for name in result.columns:
        written = np.array([float(f"{x:.6e}") for x in result[name]])
        np.testing.assert_array_equal(columns[name], written)
    assert header["Model"] == ".BICYCLE_UNDER"
    assert header["Analysis"] == "Last_Run"
    assert header["Result set"] == ".BICYCLE_UNDER.Last_Run"
    assert re.match(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d", header["Created"])


def test_adams_layout(result, tmp_path):
    lines = result.to_adams(tmp_path / "under.tab").read_text().splitlines()
    number = re.compile(r"^[-+]?\d")
    data = [line for line in lines if number.match(line)]
    head = [line for line in lines if not number.match(line)]
    assert len(data) == 301
    # header: quoted lines, then the tab-separated column names
    assert all(line.startswith('"') and line.endswith('"') for line in head[:-1])
    names = head[-1].split("\t")
    assert names[2] == ".BICYCLE_UNDER.Last_Run.yaw_rate.Q"
    assert all(re.fullmatch(r"\.BICYCLE_UNDER\.Last_Run\.[A-Za-z_]+\.[A-Z]+", n) for n in names)
    assert len(set(names)) == len(names) == len(result.columns)
    assert set(result.columns) <= set(ADAMS_NAMES)  # every column has its ADAMS name
    for line in data:
        fields = line.split("\t")
        assert len(fields) == len(names)
        assert all(re.fullmatch(r"-?\d\.\d{6}e[+-]\d\d", f) for f in fields)


def test_failed_write_leaves_no_file(result, tmp_path, monkeypatch):
    from exu_bicycle.export import atomic

    def broken(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(atomic.os, "replace", broken)
    with pytest.raises(OutputError, match="x.csv: disk full"):
        result.to_csv(tmp_path / "x.csv")
    assert list(tmp_path.iterdir()) == []


def test_result_files_are_written_together_or_not_at_all(result, tmp_path, disk_full_at_tab):
    import exu_bicycle.export as export
    csv_path, tab_path = tmp_path / "under.csv", tmp_path / "under.tab"
    disk_full_at_tab(True)
    # no old files: the CSV that was already renamed into place is taken back out
    with pytest.raises(OutputError) as caught:
        export.write_result_files(result, csv_path, tab_path)
    assert str(caught.value) == f"cannot write {tab_path}: No space left on device"
    assert list(tmp_path.iterdir()) == []
    # old files: both stay as they were
    disk_full_at_tab(False)
    csv_path.write_text("old csv")
    tab_path.write_text("old tab")
    disk_full_at_tab(True)
    with pytest.raises(OutputError):
        export.write_result_files(result, csv_path, tab_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["under.csv", "under.tab"]
    assert (csv_path.read_text(), tab_path.read_text()) == ("old csv", "old tab")
    disk_full_at_tab(False)
    export.write_result_files(result, csv_path, tab_path)
    assert read_csv(csv_path).scenario == result.scenario and read_adams(tab_path)[1]["Model"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["under.csv", "under.tab"]


def test_a_directory_in_the_way_is_named(result, tmp_path):
    import exu_bicycle.export as export
    (tmp_path / "under.tab").mkdir()
    with pytest.raises(OutputError, match="under.tab: Is a directory"):
        export.write_result_files(result, tmp_path / "under.csv", tmp_path / "under.tab")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["under.tab"]

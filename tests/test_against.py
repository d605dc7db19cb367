"""``compare --against FILE``: an external run laid over this one, from exu_bicycle's own CSV,
its ADAMS-style .tab, or a foreign CSV with a column mapping."""
import csv
import math

import numpy as np
import pytest

from exu_bicycle.cli import main
from tests.conftest import not_rendered
from tests.references.synthetic_log import write_log
from tests.test_fit import ROOT

SCENARIO = ROOT / "scenarios" / "critical.toml"
SHORT = ["--set", "simulation.end_time=4"]


def _metrics(path):
    with open(path) as stream:
        return {row["metric"]: row for row in csv.DictReader(l for l in stream if not l.startswith("#"))}


@pytest.fixture(scope="module")
def own_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("own")
    assert main(["run", str(SCENARIO), *SHORT, "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("suffix", [".csv", ".tab"])
def test_the_models_own_run_against_itself_differs_by_nothing(own_run, tmp_path, suffix, capsys,
                                                            monkeypatch):
    """Against its own .csv (the figures rendered) and .tab (the same figures, built only)."""
    if suffix == ".tab":
        not_rendered(monkeypatch)
    assert main(["compare", str(SCENARIO), *SHORT, "--against", str(own_run / f"critical{suffix}"),
                 "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "external" in printed.splitlines()[1]
    # the .tab keeps 7 digits: 1e-4 in each metric's unit (deg/s, %, s, 1/s)
    tolerance = 1e-12 if suffix == ".csv" else 1e-4
    for name, row in _metrics(tmp_path / "critical_metrics.csv").items():
        if row["external"]:
            assert float(row["external"]) == pytest.approx(float(row["multibody"]), abs=tolerance), name
    with open(tmp_path / "critical_against.csv") as stream:
        rows = list(csv.DictReader(l for l in stream if not l.startswith("#")))
    difference = np.array([float(r["yaw_rate_multibody_minus_external_deg_s"]) for r in rows])
    assert np.abs(difference).max() <= 1e-4  # .tab: %.6e of ~60 deg/s
    assert (tmp_path / "critical_against.png").stat().st_size > 0 or suffix == ".tab"


def test_a_foreign_csv_with_a_column_mapping(own_run, tmp_path, figures_not_rendered):
    with open(own_run / "critical.csv") as stream:
        rows = list(csv.DictReader(l for l in stream if not l.startswith("#")))
    column = lambda name: np.array([float(r[name]) for r in rows])  # noqa: E731
    foreign = {"t": column("time_s"), "r": np.radians(column("yaw_rate_deg_s")),
               "ay": column("lateral_acceleration_m_s2") / 9.81}
    write_log(tmp_path / "tool.csv", foreign)
    assert main(["compare", str(SCENARIO), *SHORT, "--against", str(tmp_path / "tool.csv"),
                 "--column", "time=t:s", "--column", "yaw_rate=r:rad/s", "--column",
                 "lateral_acceleration=ay:g", "--out", str(tmp_path / "out")]) == 0
    metrics = _metrics(tmp_path / "out" / "critical_metrics.csv")
    steady = metrics["steady_yaw_rate_deg_s"]
    assert float(steady["external"]) == pytest.approx(float(steady["multibody"]), rel=1e-9)
    assert math.isfinite(float(metrics["lateral_acceleration_response_time_s"]["external"]))


def test_a_bad_external_file_is_one_line_and_exit_code_2(tmp_path, capsys):
    (tmp_path / "bad.csv").write_text("time_s,speed\n0,1\n1,2\n")
    code = main(["compare", str(SCENARIO), *SHORT, "--against", str(tmp_path / "bad.csv"),
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()

"""A command's files appear together or not at all, and every target is checked before the
work (exu_bicycle.export.atomic.OutputSet). Before: a blocked figure was found after the runs
(the CSVs written, then exit 2), and an interrupt between two files left the first ones.
The interrupts here are raised where a Ctrl-C would land (deterministic, no timing)."""
import os

import pytest

from exu_bicycle.cli import main
from exu_bicycle.export.atomic import OutputSet, write_text
from tests.conftest import SCENARIOS


def _one_line_exit(capsys, code, expected_code, named):
    err = capsys.readouterr().err.strip()
    assert code == expected_code, err
    assert len(err.splitlines()) == 1 and named in err and "Traceback" not in err, err


@pytest.mark.parametrize("blocked", ["bode.png", "frequency_metrics.csv"])
def test_frequency_checks_every_target_before_it_runs(tmp_path, capsys, blocked):
    (tmp_path / f"swept_sine_{blocked}").mkdir()
    code = main(["frequency", str(SCENARIOS / "swept_sine.toml"), "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 2, f"cannot write {tmp_path / f'swept_sine_{blocked}'}: Is a directory")
    assert os.listdir(tmp_path) == [f"swept_sine_{blocked}"]  # no response CSV


def test_sine_with_dwell_checks_its_figure_before_the_runs(tmp_path, capsys):
    (tmp_path / "critical_sine_with_dwell.png").mkdir()
    code = main(["sine-with-dwell", str(SCENARIOS / "critical.toml"), "--workers", "1",
                 "--quiet", "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 2, "critical_sine_with_dwell.png: Is a directory")
    assert os.listdir(tmp_path) == ["critical_sine_with_dwell.png"]  # no runs, no sweep file


def test_steady_state_interrupted_at_its_figure_leaves_no_csv(tmp_path, capsys, monkeypatch):
    import exu_bicycle.plotting.steady_state as figures

    def ctrl_c(*_, **__):
        raise KeyboardInterrupt
    monkeypatch.setattr(figures, "handling_diagram_figure", ctrl_c)
    code = main(["steady-state", str(SCENARIOS / "critical.toml"), "--method", "constant-speed",
                 "--steer-deg", "0.2", "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 130, "exu-bicycle: interrupted")
    assert os.listdir(tmp_path) == []


def test_modes_interrupted_in_a_steady_turn_leaves_no_modes_csv(tmp_path, capsys, monkeypatch):
    import exu_bicycle.linearisation as linearisation

    def ctrl_c(*_, **__):
        raise KeyboardInterrupt
    monkeypatch.setattr(linearisation, "steady_turn", ctrl_c)
    code = main(["modes", str(SCENARIOS / "over.toml"), "--steady-steer", "1", "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 130, "exu-bicycle: interrupted")
    assert os.listdir(tmp_path) == []


def test_run_exudyn_solution_interrupted_keeps_the_old_run_whole(tmp_path, capsys, monkeypatch):
    import exu_bicycle.model as model
    old = {name: f"old {name}\n" for name in ("critical.csv", "critical.tab",
                                             "critical_exudyn_solution.txt")}
    for name, text in old.items():
        (tmp_path / name).write_text(text)

    def ctrl_c(*_, **__):
        raise KeyboardInterrupt
    monkeypatch.setattr(model, "write_solution_file", ctrl_c)
    code = main(["run", str(SCENARIOS / "critical.toml"), "--exudyn-solution",
                 "--set", "simulation.end_time=2.5", "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 130, "exu-bicycle: interrupted")
    assert {p.name: p.read_text() for p in tmp_path.iterdir()} == old  # no new CSV beside it


def test_an_output_set_puts_its_files_in_place_together_or_not_at_all(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.txt"
    b.write_text("old b\n")
    with pytest.raises(KeyboardInterrupt):
        with OutputSet([a, b]):
            write_text(a, "new a\n")
            assert not a.exists()  # staged, not yet in place
            raise KeyboardInterrupt
    assert sorted(os.listdir(tmp_path)) == ["b.txt"] and b.read_text() == "old b\n"
    with OutputSet([a, b]) as outputs:
        write_text(a, "new a\n")
        outputs.remove(b)
    assert os.listdir(tmp_path) == ["a.csv"] and a.read_text() == "new a\n"


@pytest.mark.parametrize("command, scenario, blocked", [
    ("tyre-curve", "tyre.toml", "tyre_tyre_curve.png"),
    ("linear", "critical.toml", "critical_derivation.csv"),
])
def test_a_blocked_second_file_leaves_no_first_one(tmp_path, capsys, command, scenario, blocked):
    (tmp_path / blocked).mkdir()
    code = main([command, str(SCENARIOS / scenario), "--out", str(tmp_path)])
    capsys.readouterr()
    assert code == 2
    assert os.listdir(tmp_path) == [blocked]


def test_compare_blocked_at_its_last_figure_leaves_nothing(tmp_path, capsys, figures_not_rendered):
    """compare's file names follow from its runs (a set open on the directory): a figure that
    cannot be written, found after both scenarios' CSVs, leaves none of them (the figures are
    built, not rendered: the writer that meets the directory is the same)."""
    (tmp_path / "under_path.png").mkdir()  # the last figure compare writes
    code = main(["compare", str(SCENARIOS / "critical.toml"), str(SCENARIOS / "under.toml"),
                 "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 2, "under_path.png: Is a directory")
    assert os.listdir(tmp_path) == ["under_path.png"]


def test_report_interrupted_after_its_sections_leaves_no_figure_nor_csv(tmp_path, capsys, monkeypatch,
                                                                 animations_not_drawn,
                                                                 figures_not_rendered):
    import exu_bicycle.study.report as report

    def ctrl_c(*_, **__):
        raise KeyboardInterrupt
    monkeypatch.setattr(report, "motion_lines", ctrl_c)  # after every figure and table is written
    code = main(["report", str(SCENARIOS / "critical.toml"), "--quiet", "--out", str(tmp_path)])
    _one_line_exit(capsys, code, 130, "exu-bicycle: interrupted")
    assert [p for p in os.listdir(tmp_path) if not p.startswith(".")] == []
    assert os.listdir(tmp_path) == []  # no staged temporaries left either


def test_a_set_on_a_directory_stages_every_file_below_it(tmp_path):
    (tmp_path / "old.csv").write_text("old\n")
    with pytest.raises(KeyboardInterrupt):
        with OutputSet([], directory=tmp_path):
            write_text(tmp_path / "old.csv", "new\n")
            write_text(tmp_path / "sub" / "figure.png", "x")
            raise KeyboardInterrupt
    assert (tmp_path / "old.csv").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == ["old.csv"]
    outside = tmp_path.parent / f"{tmp_path.name}_outside.txt"
    with OutputSet([], directory=tmp_path / "sub"):
        write_text(outside, "placed at once")  # not in the set's directory
        assert outside.read_text() == "placed at once"
    outside.unlink()

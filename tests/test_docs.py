"""The documentation names every scenario key and output column the code has, its links
point at files that exist, and its example output lines are what the commands print now."""
import pathlib
import re

import pytest

from exu_bicycle import COLUMNS
from exu_bicycle.parameters import keys_table

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_scenario_page_lists_every_key():
    page = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")
    for table, key in keys_table():
        assert f"| `{table}.{key.name}` |" in page, f"{table}.{key.name} missing from docs/scenarios.md"


def test_results_page_lists_every_column():
    page = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    for column, (unit, _) in COLUMNS.items():
        assert f"| `{column}` | {unit} |" in page, f"{column} missing from docs/results.md"


def test_links_point_at_files_that_exist():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if target.startswith(("http://", "https://")):
                continue
            assert (page.parent / target).exists(), f"{page.name} links to missing {target}"
    linked = set(re.findall(r"\(docs/([a-z_]+\.md)\)", (ROOT / "README.md").read_text(encoding="utf-8")))
    assert linked == {p.name for p in (ROOT / "docs").glob("*.md")}, "README does not link every page"


def test_readme_is_short():
    assert len((ROOT / "README.md").read_text(encoding="utf-8")) < 8000


# The example output lines of the pages, checked against what the commands print now: a
# change of the solver, a model or a message that moves a printed number makes this fail,
# and whoever made it updates the page (the printed line is in the failure message). Only
# what is timed is masked: "solve 17 ms", "; 0.95 s ->", "engine, 10.86 s".
SCENARIOS = ROOT / "scenarios"
FREQUENCY_CHIRP = ["--set", "speed.mode=constant", "--set", "steer.shape=swept_sine", "--set",
                   "steer.start=1", "--set", "steer.angle_deg=0.05", "--set",
                   "steer.frequency_start_hz=0.05", "--set", "steer.frequency_end_hz=5", "--set",
                   "steer.duration=80", "--set", "simulation.end_time=85"]
FIT_COLUMNS = ["--column", "time=t:s", "--column", "steering_wheel=hand_wheel:deg", "--column",
               "speed=v:km/h", "--column", "yaw_rate=gyro_z:deg/s", "--column",
               "lateral_acceleration=acc_y:m/s2"]
#: case -> (the command's arguments after exu-bicycle, the start of the printed lines that are
#: examples, the pages that show them)
EXAMPLES = {
    "run": (["run", SCENARIOS / "critical.toml", SCENARIOS / "tyre_mf.toml"],
            ("critical:", "tyre_mf:"), ["README.md", "docs/cli.md"]),
    "run note": (["run", SCENARIOS / "baseline.toml", "--set", "speed.initial=20"],
                 ("exu-bicycle: note:",), ["docs/cli.md"]),
    "lane-change": (["lane-change", SCENARIOS / "double_lane_change.toml", "--speed", "80km/h",
                     "--find-limit"], ("double_lane_change:",), ["docs/cli.md"]),
    "modes": (["modes", SCENARIOS / "critical.toml"], ("critical:",), ["docs/modes.md"]),
    "tyre-curve axle": (["tyre-curve", SCENARIOS / "tir_sedan.toml", "--set", "vehicle.cog_height=0.55",
                         "--set", "vehicle.roll_stiffness_front_share=0.7"],
                        ("tir_sedan:", "  limit a_y"), ["docs/limit.md"]),
    "steady-state": (["steady-state", SCENARIOS / "critical.toml", "--method", "constant-radius"],
                     ("critical:",), ["docs/steady_state.md"]),
    "frequency": (["frequency", SCENARIOS / "critical.toml", *FREQUENCY_CHIRP], ("critical:",),
                  ["docs/cli.md"]),
    "fit": (["fit", ROOT / "data" / "logs" / "sine_log.csv", "--scenario", SCENARIOS / "sine.toml",
             "--validate", ROOT / "data" / "logs" / "step_log.csv", *FIT_COLUMNS],
            ("sine_log:", "  tyres.", "  vehicle.", "  noise:", "  correlation", "  NRMSE",
             "  warning:", "  validate"), ["docs/fit.md", "docs/cli.md"]),
}
_TIMED = [(re.compile(r"solve \d+(\.\d+)? m?s\b"), "solve T"),
          (re.compile(r"; \d+\.\d+ s -> "), "; T -> "),
          (re.compile(r"engine, \d+\.\d+ s$"), "engine, T")]


def _masked(line: str) -> str:
    for pattern, replacement in _TIMED:
        line = pattern.sub(replacement, line)
    return line


def _documented(page: str) -> list[str]:
    """The page's lines inside ``` blocks, timings masked."""
    blocks = re.findall(r"^```[a-z]*\n(.*?)^```", (ROOT / page).read_text(encoding="utf-8"),
                        re.M | re.S)
    return [_masked(line) for block in blocks for line in block.splitlines()]


def _shown_in(line: str, documented: list[str]) -> bool:
    """``line`` is one of the documented lines, or one that ends "-> ..." (paths left out)."""
    return any(line == doc or (doc.endswith(" -> ...") and line.startswith(doc[:-3]))
               for doc in documented)


@pytest.mark.parametrize("case", EXAMPLES)
def test_example_lines_are_what_the_commands_print(case, tmp_path, capsys, figures_not_rendered):
    from exu_bicycle.cli import main  # the printed lines are what is checked, not the figures
    arguments, starts, pages = EXAMPLES[case]
    assert main([*map(str, arguments), "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    printed = [_masked(line.replace(str(tmp_path), "output"))
               for line in (captured.out + captured.err).splitlines() if line.startswith(starts)]
    assert printed, "the command printed no result line"
    for page in pages:  # a page shows the lines it has a line of the same first three words of
        documented = _documented(page)
        shown = [line for line in printed
                 if any(doc.split()[:3] == line.split()[:3] for doc in documented)]
        assert shown, f"{page} shows none of the lines {printed}"
        for line in shown:
            assert _shown_in(line, documented), f"{page} does not show this line as printed now:\n{line}"

"""The documentation names every scenario key and output column the code has, and its links
point at files that exist."""
import pathlib
import re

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

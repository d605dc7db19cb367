"""The README documents every scenario key and output column that the code has."""
from exu_bicycle import COLUMNS
from exu_bicycle.parameters import keys_table

from conftest import ROOT


def test_readme_lists_every_key_and_column():
    readme = (ROOT / "README.md").read_text()
    for table, key in keys_table():
        assert f"| `{table}.{key.name}` |" in readme, f"{table}.{key.name} missing from README"
    for column, (unit, _) in COLUMNS.items():
        assert f"| `{column}` | {unit} |" in readme, f"{column} missing from README"

"""Result files, each written atomically (a failed write never leaves half a file):

- :mod:`.atomic`: the atomic write of one or several files, :func:`.atomic.check_target`;
- :mod:`.tables`: CSV (a Result with its metadata, numeric columns, small tables);
- :mod:`.adams`: the ADAMS PostProcessor spreadsheet layout (``.tab``).

:func:`write_result_files` writes a run's CSV and ``.tab`` together: both or neither.
"""
from __future__ import annotations

import pathlib

from ..result import Result
from .adams import adams_text
from .atomic import write_files
from .tables import csv_text


def write_result_files(result: Result, csv_path: str | pathlib.Path,
                       adams_path: str | pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """A run's CSV and ADAMS-style file, written together: both or neither
    (:func:`~exu_bicycle.export.atomic.write_files`)."""
    csv_path, adams_path = pathlib.Path(csv_path), pathlib.Path(adams_path)
    write_files({csv_path: csv_text(result), adams_path: adams_text(result)})
    return csv_path, adams_path

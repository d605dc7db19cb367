"""`exu-bicycle --help` and every command's --help render (argparse formats each help text with
%: a bare "95 %" in the fit command's help made `exu-bicycle --help` a TypeError traceback)."""
import argparse

import pytest

from exu_bicycle.cli import _parser, main


def _commands():
    parser = _parser()
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return sorted(actions[0].choices)


@pytest.mark.parametrize("argv", [["--help"], *([name, "--help"] for name in _commands())],
                         ids=lambda argv: " ".join(argv))
def test_help_renders(argv, capsys):
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: ")
    assert "Traceback" not in out

"""`leacl teachers list`."""

from __future__ import annotations

from typer.testing import CliRunner

from leacl.teachers import available


def test_list_shows_every_teacher_with_requirements() -> None:
    from leacl.cli import app

    result = CliRunner().invoke(app, ["teachers", "list"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    for name in available():
        assert name in result.output
    ladder_row = next(line for line in result.output.splitlines() if "ladder-adr" in line)
    assert "ladder" in ladder_row and "success or return_range" in ladder_row

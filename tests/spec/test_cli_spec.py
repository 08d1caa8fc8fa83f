"""`leacl spec check|fmt|show|vocabulary` behave like compiler tools."""

from __future__ import annotations

from typer.testing import CliRunner

from leacl.cli import app
from leacl.spec.reader import parse

runner = CliRunner()


def test_check_clean_file(tmp_path, drawer_text):
    path = tmp_path / "ok.bddl"
    path.write_text(drawer_text)
    result = runner.invoke(app, ["spec", "check", str(path)])
    assert result.exit_code == 0, result.output


def test_check_reports_file_line_col_and_fails(tmp_path, drawer_text):
    path = tmp_path / "bad.bddl"
    path.write_text(drawer_text.replace("(Open wooden_cabinet_1_bottom_region)",
                                        "(Opne wooden_cabinet_1_bottom_regio)"))
    result = runner.invoke(app, ["spec", "check", str(path)])
    assert result.exit_code == 1
    lines = [line for line in result.output.splitlines() if line.startswith(str(path))]
    assert any("error[unknown-predicate]" in line and "'Open'" in line for line in lines)
    line_no = drawer_text.splitlines().index("    (And (Open wooden_cabinet_1_bottom_region))") + 1
    assert any(line.startswith(f"{path}:{line_no}:10:") for line in lines), lines


def test_check_against_scene(tmp_path, drawer_text, mug_text):
    sub = tmp_path / "sub.bddl"
    sub.write_text(mug_text)
    scene = tmp_path / "scene.bddl"
    scene.write_text(drawer_text)
    result = runner.invoke(app, ["spec", "check", str(sub), "--scene", str(scene)])
    assert result.exit_code == 1 and "not-in-scene" in result.output


def test_check_unbalanced_file(tmp_path, drawer_text):
    path = tmp_path / "cut.bddl"
    path.write_text(drawer_text[:200])
    result = runner.invoke(app, ["spec", "check", str(path)])
    assert result.exit_code == 1 and "unbalanced-paren" in result.output


def test_fmt_prints_canonical_text_that_reads_back(tmp_path, drawer_text):
    path = tmp_path / "d.bddl"
    path.write_text(drawer_text)
    result = runner.invoke(app, ["spec", "fmt", str(path)])
    assert result.exit_code == 0
    assert parse(result.output).unwrap() == parse(drawer_text).unwrap()
    assert runner.invoke(app, ["spec", "fmt", str(path), "--write"]).exit_code == 0
    assert path.read_text() == result.output


def test_show_summarises(tmp_path, drawer_text):
    path = tmp_path / "d.bddl"
    path.write_text(drawer_text)
    result = runner.invoke(app, ["spec", "show", str(path)])
    assert result.exit_code == 0
    assert "open the bottom drawer of the cabinet" in result.output
    assert "(And (Open wooden_cabinet_1_bottom_region))" in result.output


def test_vocabulary_lists_every_predicate():
    from leacl.spec.vocabulary import predicate_names

    result = runner.invoke(app, ["spec", "vocabulary"])
    assert result.exit_code == 0
    for name in predicate_names():
        assert f"`({name}" in result.output


def _commented(drawer_text: str) -> str:
    lines = drawer_text.splitlines()
    goal = next(i for i, line in enumerate(lines) if "(Open " in line)
    lines[goal] += "  ; the target state"
    lines.insert(goal, "; why this goal")
    return "; header\n" + "\n".join(lines) + "\n; footer\n"


def test_fmt_write_keeps_comments_mode_and_symlink(tmp_path, drawer_text):
    target = tmp_path / "real.bddl"
    target.write_text(_commented(drawer_text))
    target.chmod(0o640)
    link = tmp_path / "link.bddl"
    link.symlink_to(target)
    assert runner.invoke(app, ["spec", "fmt", str(link), "--write"]).exit_code == 0
    text = target.read_text()
    assert link.is_symlink() and (target.stat().st_mode & 0o777) == 0o640
    assert parse(text).unwrap() == parse(drawer_text).unwrap()
    lines = text.splitlines()
    assert lines[0] == "; header" and lines[-1] == "; footer"
    goal = next(i for i, line in enumerate(lines) if "(Open " in line)
    assert lines[goal].endswith("  ; the target state")
    assert lines[goal - 1].strip() == "; why this goal"
    # Formatting is idempotent: a second pass changes nothing.
    assert runner.invoke(app, ["spec", "fmt", str(target)]).output == text

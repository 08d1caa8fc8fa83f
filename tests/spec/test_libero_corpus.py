"""Every BDDL file LIBERO ships parses, validates clean, round-trips, and still builds the same
scene through LIBERO's own parser after printing."""

from __future__ import annotations

from pathlib import Path

from bddl.parsing import scan_tokens  # noqa: F401  (LIBERO's parser dependency, imported early)

from leacl.spec.diagnostics import Severity
from leacl.spec.printer import format_problem
from leacl.spec.reader import load, parse
from leacl.spec.validate import validate

# Files that genuinely cannot validate, with the reason it is the data's fault, not ours.
KNOWN_INVALID = {
    "libero_object_temp_y0.5/pick_up_the_cream_cheese_and_place_it_in_the_basket.bddl": (
        "bad-range",
        "LIBERO-PRO's y+0.5 perturbation produced :ranges (0.025 0.225 0.075 0.205) with "
        "y_min > y_max for target_object_region; LIBERO's sampler silently accepts reversed "
        "bounds, so the region is not what its author meant",
    ),
}


def _key(path: Path) -> str:
    return f"{path.parent.name}/{path.name}"


def test_every_shipped_file_parses_validates_and_round_trips(libero_files):
    invalid: dict[str, list[str]] = {}
    for path in libero_files:
        result = load(path)
        assert result.ok, [d.format() for d in result.diagnostics]
        problem = result.unwrap()
        errors = [d for d in validate(problem, file=str(path)) if d.severity is Severity.ERROR]
        if errors:
            invalid[_key(path)] = [d.code for d in errors]
        again = parse(format_problem(problem))
        assert again.ok and again.unwrap() == problem, _key(path)
    print(f"\n{len(libero_files)} LIBERO BDDL files parsed, validated and round-tripped; "
          f"{len(invalid)} known-invalid: {sorted(invalid)}")
    assert len(libero_files) >= 700
    assert {k: v[0] for k, v in KNOWN_INVALID.items()} == {k: v[0] for k, v in invalid.items()}


def test_printed_files_build_the_same_scene_in_libero(libero_files, tmp_path):
    """LIBERO's own `robosuite_parse_problem` reads our canonical text to the same dict."""
    from leacl.libero_setup import prepare_libero

    prepare_libero()
    from libero.libero.envs.bddl_utils import robosuite_parse_problem

    printed = tmp_path / "printed.bddl"
    for path in libero_files:
        printed.write_text(format_problem(load(path).unwrap()), encoding="utf-8")
        assert robosuite_parse_problem(str(printed)) == robosuite_parse_problem(str(path)), path

"""The Python examples run as a user would run them, and type-check with `mypy --strict`
against the package's stubs (so the README's flow, `systems.build("dc-motor")` giving a
`System`, holds for type checkers)."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


def test_there_are_examples():
    assert len(SCRIPTS) >= 3


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_the_example_runs(script, tmp_path):
    out = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip(), "an example says what it did"


def test_the_examples_type_check_strictly():
    from mypy import api as mypy
    # pymdptoolbox has no type information; everything else, rlcontrol included, is checked.
    stdout, stderr, status = mypy.run(
        ["--strict", "--ignore-missing-imports", "--no-incremental", *map(str, SCRIPTS)]
    )
    assert status == 0, stdout + stderr


def test_the_typed_system_names_are_the_catalogs():
    """`systems.build`'s overloads list the names by kind for type checkers; they must be the
    catalog's, each under its kind."""
    import rlcontrol

    kinds = {name: rlcontrol.systems.info(name)["kind"] for name in rlcontrol.systems.names()}
    assert sorted(rlcontrol.systems.FINITE) == sorted(n for n, k in kinds.items() if k == "finite")
    assert sorted(rlcontrol.systems.CONTINUOUS) == sorted(n for n, k in kinds.items() if k == "continuous")

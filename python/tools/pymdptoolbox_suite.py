"""Runs pymdptoolbox's own test files against pymdptoolbox and against rlcontrol's drop-in,
and prints how many pass with each.

    python python/tools/pymdptoolbox_suite.py PATH/TO/pymdptoolbox/src/tests

The test files are pymdptoolbox's (its repository's ``src/tests``; they are not in its PyPI
package, so give the path of a checkout). They import ``mdptoolbox`` and ``nose.tools``:
the run "theirs" uses the installed pymdptoolbox, the run "ours" puts a package named
``mdptoolbox`` first on the path that is ``rlcontrol.mdptoolbox``; ``nose.tools`` (nose does
not import on Python 3.10+) is provided by a few lines over ``unittest``'s assertions. Each
run is pytest in a subprocess; the script prints one line per run and every test that does not pass
in both.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

NOSE_TOOLS = '''
import unittest as _unittest
_case = _unittest.TestCase()
_case.maxDiff = None
assert_true = _case.assertTrue
assert_false = _case.assertFalse
assert_equal = _case.assertEqual
assert_is_none = _case.assertIsNone
assert_raises = _case.assertRaises
assert_almost_equal = _case.assertAlmostEqual
'''

DROP_IN = '''
import sys, rlcontrol.mdptoolbox as _dropin
import rlcontrol.mdptoolbox.example, rlcontrol.mdptoolbox.mdp, rlcontrol.mdptoolbox.util
import rlcontrol.mdptoolbox.error
sys.modules[__name__] = _dropin
for _name in ("example", "mdp", "util", "error"):
    sys.modules[__name__ + "." + _name] = getattr(_dropin, _name)
'''

REPORTER = '''
import json, pytest
class _Outcomes:
    def __init__(self):
        self.outcomes = {}
    def pytest_runtest_logreport(self, report):
        if report.when == "call" or report.outcome != "passed":
            self.outcomes[report.nodeid] = report.outcome
plugin = _Outcomes()
pytest.main(["-q", "-p", "no:cacheprovider", "tests"], plugins=[plugin])
print("OUTCOMES " + json.dumps(plugin.outcomes))
'''


def run(tests: Path, ours: bool) -> dict:
    """The outcome of every test of pymdptoolbox's files with one toolbox."""
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        shutil.copytree(tests, root / "tests")
        (root / "nose").mkdir()
        (root / "nose" / "__init__.py").write_text("")
        (root / "nose" / "tools.py").write_text(NOSE_TOOLS)
        if ours:
            (root / "mdptoolbox").mkdir()
            (root / "mdptoolbox" / "__init__.py").write_text(DROP_IN)
        out = subprocess.run(
            [sys.executable, "-c", REPORTER], cwd=root, capture_output=True, text=True,
            env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"},
        )
        line = next((l for l in out.stdout.splitlines() if l.startswith("OUTCOMES ")), None)
        if line is None:
            raise SystemExit(f"the run did not finish:\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}")
        return json.loads(line[len("OUTCOMES "):])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tests", type=Path, help="pymdptoolbox's src/tests directory")
    args = parser.parse_args()
    results = {name: run(args.tests, ours) for name, ours in (("pymdptoolbox", False), ("rlcontrol.mdptoolbox", True))}
    for name, outcomes in results.items():
        passed = sum(o == "passed" for o in outcomes.values())
        print(f"{name:22s} {passed:3d} of {len(outcomes)} pass")
    theirs, ours = results["pymdptoolbox"], results["rlcontrol.mdptoolbox"]
    for test in sorted(set(theirs) | set(ours)):
        a, b = theirs.get(test, "missing"), ours.get(test, "missing")
        if a != b or a != "passed":
            print(f"  {test}: pymdptoolbox {a}, drop-in {b}")


if __name__ == "__main__":
    main()

"""Regenerates everything written from the library's settings structs: the settings tables of
docs/algorithms.md (by the Rust test that checks them) and the ``__new__`` signatures of the
Python type stubs (python/tools/stubgen.py). Run it with the virtual environment's Python, after
rebuilding the extension when the Rust sources changed::

    .venv/bin/python python/tools/regenerate.py
"""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def main() -> int:
    env = dict(os.environ, RLCONTROL_REGENERATE="1")
    command = ["cargo", "test", "-q", "-p", "rlcontrol", "--test", "settings_tables"]
    done = subprocess.run(command, cwd=ROOT, env=env)
    if done.returncode != 0:
        return done.returncode
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import stubgen

    return stubgen.main([])


if __name__ == "__main__":
    sys.exit(main())

"""The literature's reference results, computed by the library, and their report page.

``rlcontrol.reproduce()`` runs the same sections and checks as ``rlcontrol reproduce`` on
the command line; with ``report="DIR"`` it also writes the same static page
(``DIR/index.html`` with the regenerated figures as SVG files beside it)::

    import rlcontrol
    result = rlcontrol.reproduce(section="3", report="reference-report")
    result.all_exact_pass, result.passed, result.exact
    result.report          # Path("reference-report/index.html"): open it in a browser
    print(result)          # the table of checks
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Union

from . import _rlcontrol

__all__ = ["Check", "Reproduction", "reproduce"]


@dataclass(frozen=True)
class Check:
    """One compared result: what the toolbox computes beside what the literature reports.

    ``exact`` checks (an exact reference: a mismatch is an error) ``pass`` or fail;
    statistical ones (a figure of a stochastic experiment) match or differ.
    """

    section: str
    name: str
    computed: str
    reference: str
    exact: bool
    passed: bool

    @property
    def verdict(self) -> str:
        """``pass``/``FAIL`` for an exact check, ``matches``/``differs`` for a statistical one."""
        if self.exact:
            return "pass" if self.passed else "FAIL"
        return "matches" if self.passed else "differs"

    @classmethod
    def _from_json(cls, item: dict) -> "Check":
        return cls(
            section=item["section"],
            name=item["name"],
            computed=item["computed"],
            reference=item["reference"],
            exact=item["exact"],
            passed=item["pass"],
        )


@dataclass(frozen=True)
class Reproduction:
    """What ``reproduce`` computed: every check, the counts, and the report page if written."""

    checks: list = field(repr=False)
    seconds: float
    report: Optional[Path]
    figures: list = field(repr=False)
    summary_text: str = field(default="", repr=False)
    verbose_text: str = field(default="", repr=False)

    @property
    def exact(self) -> int:
        """The number of exact checks."""
        return sum(c.exact for c in self.checks)

    @property
    def passed(self) -> int:
        """The number of exact checks that pass."""
        return sum(c.exact and c.passed for c in self.checks)

    @property
    def failed(self) -> int:
        """The number of exact checks that fail."""
        return self.exact - self.passed

    @property
    def statistical(self) -> int:
        """The number of statistical comparisons."""
        return len(self.checks) - self.exact

    @property
    def matching(self) -> int:
        """The number of statistical comparisons that match the literature's figures."""
        return sum((not c.exact) and c.passed for c in self.checks)

    @property
    def all_exact_pass(self) -> bool:
        """Whether every exact check passes (what decides ``rlcontrol reproduce``'s exit status)."""
        return self.failed == 0

    def text(self, verbose: bool = False) -> str:
        """What ``rlcontrol reproduce`` prints, within 100 columns: a line per section with
        its counts, its failures and statistical comparisons, and the totals; with
        ``verbose`` (``--verbose``) every check."""
        return self.verbose_text if verbose else self.summary_text

    def table(self) -> str:
        """Every check as a table within 100 columns (``text(verbose=True)``)."""
        return self.text(verbose=True)

    def __str__(self) -> str:
        text = self.text().rstrip("\n")
        if self.report is not None:
            text += f"\nreport: {self.report}"
        return text


def _print_check(check: Check) -> None:
    print(f"  {check.verdict:<7} {check.section}: {check.name}", file=sys.stderr)


def reproduce(
    section: Optional[str] = None,
    report: Union[str, Path, None] = None,
    overwrite: bool = False,
    progress: Union[bool, Callable[[Check], object]] = False,
) -> Reproduction:
    """Computes the literature's reference results and compares them (``rlcontrol reproduce``).

    Args:
        section: the sections to run, as ``rlcontrol reproduce --section``: chapters of the
            notes (``"1"``, ``"3,4"``, ``"§8"``) or the start of their names (``"exact"``,
            ``"classical"``, ``"function"``, ``"fitted"``, ``"online"``, ``"beyond"``); all
            when ``None``.
        report: a directory to write the report page into: ``index.html`` with every check
            and the notes' figures and tables regenerated, SVG files beside it (no network
            needed to view it).
        overwrite: replace an existing page in ``report`` (refused otherwise, before any work).
        progress: ``True`` prints a line per finished check to standard error; a callable is
            called with each finished :class:`Check`.

    Returns:
        A :class:`Reproduction` with every check and the counts; ``report`` is the page's path.

    Raises:
        InvalidInputError: an unknown section.
        FileError: the page exists (without ``overwrite``) or cannot be written.
        KeyboardInterrupt: Ctrl-C, noticed at the next check; no page is written.
    """
    if progress is True:
        callback: Optional[Callable[[Check], object]] = _print_check
    elif progress is False or progress is None:
        callback = None
    else:
        callback = progress

    def on_check(text: str) -> None:
        if callback is not None:
            callback(Check._from_json(json.loads(text)))

    directory = None if report is None else Path(report)
    summary = json.loads(
        _rlcontrol.reproduce(
            section=section,
            report=directory,
            overwrite=overwrite,
            progress=on_check if callback is not None else None,
        )
    )
    return Reproduction(
        checks=[Check._from_json(item) for item in summary["checks"]],
        seconds=summary["seconds"],
        report=None if summary["report"] is None else Path(summary["report"]),
        figures=[Path(f) for f in summary["figures"]],
        summary_text=summary["text"],
        verbose_text=summary["text_verbose"],
    )

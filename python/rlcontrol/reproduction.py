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
    """One compared result: what the toolbox computes beside what its source reports.

    ``source`` says what it is compared with: ``{"kind": "notes", "at": "Ex. 5.1"}`` (a place
    in the lecture notes), ``book``, ``paper``, ``software`` (another toolbox) or ``toolbox``
    (the toolbox's own threshold). ``exact`` checks (a mismatch is an error) ``pass`` or
    ``FAIL``; a statistical figure of the literature located in the toolbox's distribution of
    seeded replications (``distribution``: its percentile, quantiles and replications) is
    ``typical`` or ``ATYPICAL``; a claim of the literature ``agrees`` or ``differs``; an own
    threshold ``meets`` or ``misses``.
    """

    section: str
    name: str
    computed: str
    reference: str
    exact: bool
    passed: bool
    source: dict = field(default_factory=dict)
    verdict: str = ""
    distribution: Optional[dict] = None

    @classmethod
    def _from_json(cls, item: dict) -> "Check":
        return cls(
            section=item["section"],
            name=item["name"],
            computed=item["computed"],
            reference=item["reference"],
            exact=item["exact"],
            passed=item["pass"],
            source=item["source"],
            verdict=item["verdict"],
            distribution=item.get("distribution"),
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
        """The number of statistical checks that agree with their source (typical, agrees,
        meets)."""
        return sum((not c.exact) and c.passed for c in self.checks)

    @property
    def literature(self) -> int:
        """The number of statistical comparisons with the literature (not own thresholds)."""
        return sum((not c.exact) and c.source.get("kind") != "toolbox" for c in self.checks)

    @property
    def typical(self) -> int:
        """The statistical comparisons with the literature that are typical or agree."""
        return sum(
            (not c.exact) and c.source.get("kind") != "toolbox" and c.passed for c in self.checks
        )

    @property
    def own(self) -> int:
        """The number of statistical checks against the toolbox's own thresholds."""
        return sum((not c.exact) and c.source.get("kind") == "toolbox" for c in self.checks)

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
    thorough: bool = False,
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
        thorough: also the distributions that take minutes (``--thorough``): Ex. 8.1 and
            8.2 replicated over fresh sample sets.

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
            thorough=thorough,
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

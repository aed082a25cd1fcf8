"""``rlcontrol.reproduce``: the CLI's reference checks and report page, from Python."""

import pytest

import rlcontrol


def test_exact_dp_section_is_the_clis(cli):
    result = rlcontrol.reproduce(section="3")
    assert result.all_exact_pass
    assert result.exact == result.passed > 10
    assert result.report is None and result.figures == []
    report = cli("reproduce", "--section", "3")
    assert report["failed"] == 0
    assert [
        (c.section, c.name, c.computed, c.reference, c.exact, c.passed, c.source, c.verdict)
        for c in result.checks
    ] == [
        (
            c["section"],
            c["name"],
            c["computed"],
            c["reference"],
            c["exact"],
            c["pass"],
            c["source"],
            c["verdict"],
        )
        for c in report["checks"]
    ]
    # Every check names its source: the notes' place, another toolbox or the toolbox's own.
    assert {c.source["kind"] for c in result.checks} <= {"notes", "software", "toolbox"}
    assert any(c.source.get("at") == "Ex. 3.1, Table 3.1" for c in result.checks)
    text = str(result)
    assert f"exact checks {result.passed}/{result.exact} pass" in text
    # The CLI's text: short by default, every check with verbose, within 100 columns.
    import subprocess
    from conftest import ROOT, cli_command

    done = subprocess.run([*cli_command(), "reproduce", "--section", "3"], cwd=ROOT, capture_output=True, text=True)
    # The same lines but the seconds, which differ from run to run.
    strip = lambda t: [line.rsplit(" (", 1)[0] for line in t.strip().splitlines()]  # noqa: E731
    assert strip(text) == strip(done.stdout)
    verbose = result.text(verbose=True)
    assert all(c.name.split()[0] in verbose for c in result.checks)
    assert max(len(line) for line in (text + "\n" + verbose).splitlines()) <= 100


def test_progress_sees_every_check_in_order():
    seen = []
    result = rlcontrol.reproduce(section="1", progress=seen.append)
    assert seen == result.checks
    assert all(isinstance(c, rlcontrol.reproduction.Check) for c in seen)
    assert {c.verdict for c in seen} <= {
        "pass",
        "FAIL",
        "typical",
        "ATYPICAL",
        "agrees",
        "differs",
        "meets",
        "misses",
    }


def test_a_progress_error_stops_the_run():
    def fail(check):
        raise RuntimeError(f"stop at {check.name}")

    with pytest.raises(RuntimeError, match="stop at"):
        rlcontrol.reproduce(section="1", progress=fail)


def test_report_page_written_and_never_replaced(tmp_path):
    directory = tmp_path / "report"
    result = rlcontrol.reproduce(section="7", report=directory)
    index = directory / "index.html"
    assert result.report == index and index.is_file()
    html = index.read_text()
    assert result.figures, "section 7 draws the Rosenbrock fits"
    for figure in result.figures:
        assert figure.parent == directory and figure.suffix == ".svg"
        assert figure.read_text().lstrip().startswith("<")
        assert figure.name in html
    for check in result.checks:
        assert check.verdict in html
    before = index.read_bytes()
    with pytest.raises(rlcontrol.FileError, match="index.html"):
        rlcontrol.reproduce(section="3", report=directory)
    assert index.read_bytes() == before
    again = rlcontrol.reproduce(section="3", report=directory, overwrite=True)
    assert again.report == index and index.read_bytes() != before


def test_unknown_section_is_invalid_input():
    with pytest.raises(rlcontrol.InvalidInputError, match="nonsense"):
        rlcontrol.reproduce(section="nonsense")

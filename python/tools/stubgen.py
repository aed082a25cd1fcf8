"""Writes the ``__new__`` signatures of the settings classes in ``rlcontrol/_rlcontrol.pyi``
from the library's settings structs (``rlcontrol._rlcontrol.settings_schema()``: every keyword
with its default and type), and tells how a stub differs from them.

    .venv/bin/python python/tools/stubgen.py          # rewrite the stubs
    .venv/bin/python python/tools/stubgen.py --check  # exit 1 when they differ

The extension must be built from the current sources first (``pip install .`` or ``maturin
develop --release``); ``python/tools/regenerate.py`` also regenerates docs/algorithms.md.
"""

import ast
import re
import sys
import textwrap
from pathlib import Path
from typing import Any, Dict, List, Optional

STUB = Path(__file__).resolve().parents[1] / "rlcontrol" / "_rlcontrol.pyi"

#: How to regenerate, for the messages of the checks.
COMMAND = ".venv/bin/python python/tools/stubgen.py (or python/tools/regenerate.py)"

_DOC = (
    "Settings from keywords with the library's defaults (written by python/tools/stubgen.py "
    "from the settings struct); an unknown keyword or a bad value raises "
    ":class:`InvalidInputError` naming it."
)


def _docstring(keywords: List[Dict[str, Any]]) -> List[str]:
    """The ``__new__`` docstring: what every keyword is (the field's doc comment)."""
    fill = lambda text, first, rest: textwrap.wrap(  # noqa: E731
        text, width=96, initial_indent=first, subsequent_indent=rest, break_on_hyphens=False
    )
    lines = fill('"""' + _DOC, " " * 8, " " * 8)
    for k in keywords:
        lines.append("")
        lines += fill(f"``{k['name']}``: {k['description']}", " " * 8, " " * 10)
    lines[-1] += '"""'
    return lines


def schema() -> Dict[str, List[Dict[str, Any]]]:
    """Every settings class's keywords, from the installed extension."""
    from rlcontrol import _keywords

    return _keywords.schema()


def method(name: str, keywords: List[Dict[str, Any]]) -> List[str]:
    """The stub's ``__new__`` of settings class ``name``."""
    from rlcontrol import _keywords

    lines = ["    def __new__(", "        cls,"]
    if keywords:
        lines.append("        *,")
    for k in keywords:
        lines.append(
            f"        {k['name']}: {_keywords.annotation(k['type'])} = {_keywords.literal(k['default'])},"
        )
    lines.append(f'    ) -> "{name}":')
    lines.extend(_docstring(keywords))
    return lines


def _class_span(lines: List[str], name: str) -> Optional[range]:
    """The lines of ``class name`` (up to the next top-level statement)."""
    start = next((i for i, l in enumerate(lines) if re.match(rf"class {name}\b[(:]", l)), None)
    if start is None:
        return None
    end = start + 1
    while end < len(lines) and (not lines[end] or lines[end][0] in " \t"):
        end += 1
    while end > start + 1 and not lines[end - 1].strip():
        end -= 1
    return range(start, end)


def _method_span(lines: List[str], span: range, name: str) -> Optional[range]:
    """The lines of the ``__new__`` of the class at ``span``, with its docstring."""
    start = next((i for i in span if lines[i].startswith("    def __new__(")), None)
    if start is None:
        return None
    end = next(i for i in range(start, span.stop) if f'-> "{name}":' in lines[i])
    rest = lines[end].split(f'-> "{name}":', 1)[1].strip()
    if rest:  # `-> "Name": ...` or a docstring on the same line
        return range(start, end + 1)
    first = end + 1
    if first < span.stop and lines[first].strip().startswith('"""'):
        body = lines[first].strip()
        if body.count('"""') >= 2 and len(body) > 3:
            return range(start, first + 1)
        last = next(i for i in range(first + 1, span.stop) if '"""' in lines[i])
        return range(start, last + 1)
    return range(start, end + 1)


def regenerate(text: str, classes: Dict[str, List[Dict[str, Any]]]) -> str:
    """``text`` with the ``__new__`` of every settings class written from ``classes``."""
    lines = text.split("\n")
    for name, keywords in classes.items():
        span = _class_span(lines, name)
        if span is None:
            raise ValueError(f"the stub has no class {name}: add it, then run {COMMAND}")
        new = method(name, keywords)
        old = _method_span(lines, span, name)
        if old is None:  # before the first method, or at the end of the class
            at = next((i for i in span if lines[i].startswith("    def ")), span.stop)
            lines[at:at] = new
        else:
            lines[old.start : old.stop] = new
    return "\n".join(lines)


def differences(text: str, classes: Dict[str, List[Dict[str, Any]]]) -> List[str]:
    """How the stub's ``__new__`` signatures differ from the library's settings: a setting
    without a keyword, a keyword that is no setting, or another default."""
    tree = ast.parse(text)
    stubbed = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    found = []
    for name, keywords in classes.items():
        node = stubbed.get(name)
        new = None
        if node is not None:
            new = next(
                (f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__new__"), None
            )
        if new is None:
            found.append(f"{name}: no __new__ in the stub")
            continue
        args = new.args
        given = {a.arg: d for a, d in zip(args.kwonlyargs, args.kw_defaults)}
        if args.kwarg is not None:
            found.append(f"{name}: __new__ takes **{args.kwarg.arg} instead of its keywords")
        wanted = [k["name"] for k in keywords]
        for k in keywords:
            if k["name"] not in given:
                found.append(f"{name}: the library's setting {k['name']!r} has no keyword in the stub")
                continue
            default = given[k["name"]]
            try:
                value = ast.literal_eval(default) if default is not None else inspect_missing
            except ValueError:
                value = ast.unparse(default)
            if value != k["default"] or type(value) is not type(k["default"]):
                found.append(
                    f"{name}: keyword {k['name']!r} defaults to {ast.unparse(default) if default else 'nothing'}"
                    f" in the stub, {k['default']!r} in the library"
                )
        for extra in given:
            if extra not in wanted:
                found.append(f"{name}: the stub's keyword {extra!r} is no setting of the library")
        if [a for a in given if a in wanted] != [w for w in wanted if w in given]:
            found.append(f"{name}: the stub's keywords are not in the library's order")
    return found


inspect_missing = object()


def main(argv: List[str]) -> int:
    classes = schema()
    text = STUB.read_text(encoding="utf-8")
    if "--check" in argv:
        found = differences(text, classes)
        if regenerate(text, classes) != text and not found:
            found.append("the stubs' __new__ signatures are not as the generator writes them")
        for line in found:
            print(line)
        if found:
            print(f"regenerate with: {COMMAND}")
        return 1 if found else 0
    new = regenerate(text, classes)
    if new != text:
        STUB.write_text(new, encoding="utf-8")
        print(f"rewrote {STUB}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

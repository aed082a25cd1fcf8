"""The keywords of the settings classes, from the library's settings structs.

Every settings class (``QIteration``, ``QLearning``, ``Lspi``, ...) is built from keywords that
are the fields of a settings struct of the library. ``_rlcontrol.settings_schema()`` lists them
from the struct's schema — name, default, type and the field's doc comment — and
:func:`install` gives each class a real ``__signature__`` (keyword-only parameters with the
library's defaults, so ``inspect.signature`` and ``help`` show them) and a "Keywords" section
of its docstring. ``python/tools/stubgen.py`` writes the ``__new__`` signatures of the type
stubs from the same lists, and ``python/tests/test_keywords.py`` holds the stubs to them.
"""

import inspect
import json
import textwrap
from typing import Any, Dict, List

from . import _rlcontrol

#: The heading of the generated docstring section.
SECTION = "Keywords"

#: Python annotations of the library's structured types (in the stubs' aliases).
_NAMED = {"Schedule": "_Schedule", "Exploration": "_Exploration", "ApproximatorSpec": "_Approximator"}

#: What the classes accept besides the library's forms.
_SHORTHANDS = {
    "Schedule": "a number is the constant schedule; or a dict such as "
    "{'kind': 'exponential', 'initial': 1.0, 'decay': 0.99, 'per': 'trial'}",
    "Exploration": "a number is ε-greedy with that constant ε; or a dict such as "
    "{'kind': 'boltzmann', 'temperature': 1.0} or {'kind': 'greedy'}",
}


def schema() -> Dict[str, List[Dict[str, Any]]]:
    """Every settings class's keywords (see ``_rlcontrol.settings_schema``)."""
    return _rlcontrol.settings_schema()


def split_alternatives(kind: str) -> List[str]:
    """The alternatives of a type summary (``a | b``), brackets kept whole."""
    parts, depth, current = [], 0, ""
    i = 0
    while i < len(kind):
        c = kind[i]
        if c == "[":
            depth += 1
        elif c == "]":
            depth -= 1
        if depth == 0 and kind.startswith(" | ", i):
            parts.append(current)
            current = ""
            i += 3
            continue
        current += c
        i += 1
    parts.append(current)
    return parts


def annotation(kind: str) -> str:
    """The stubs' annotation of a type summary: ``number`` is ``float``, ``"a" | "b"`` is
    ``Literal["a", "b"]``, ``T | null`` is ``Optional[T]``, ``[T]`` is ``Sequence[T]``."""
    parts = split_alternatives(kind)
    optional = "null" in parts
    literals = [p for p in parts if p.startswith('"')]
    others = [p for p in parts if p != "null" and not p.startswith('"')]
    types: List[str] = []
    for part in others:
        if part.startswith("["):
            types.append(f"Sequence[{annotation(part[1:-1])}]")
        else:
            types.append(
                {"number": "float", "integer": "int", "boolean": "bool", "string": "str"}.get(
                    part, _NAMED.get(part, "Dict[str, Any]")
                )
            )
    if literals:
        if literals == ['"rayon"', '"sequential"']:
            types.append("_Parallelism")
        else:
            types.append(f"Literal[{', '.join(literals)}]")
    if not types:
        return "None"
    inner = types[0] if len(types) == 1 else f"Union[{', '.join(types)}]"
    return f"Optional[{inner}]" if optional else inner


def literal(value: Any) -> str:
    """A default as Python source (double-quoted strings, as the stubs write them)."""
    if value is None or isinstance(value, bool):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{literal(k)}: {literal(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no literal for {value!r}")


def signature(keywords: List[Dict[str, Any]]) -> inspect.Signature:
    """Keyword-only parameters with the library's defaults."""
    return inspect.Signature(
        [inspect.Parameter(k["name"], inspect.Parameter.KEYWORD_ONLY, default=k["default"]) for k in keywords]
    )


def _indented(text: str) -> str:
    return textwrap.fill(text, width=92, initial_indent="    ", subsequent_indent="    ", break_on_hyphens=False)


def section(keywords: List[Dict[str, Any]]) -> str:
    """The docstring section of the keywords: each with its type, default and meaning."""
    lines = [SECTION, "-" * len(SECTION)]
    shorthands = []
    for k in keywords:
        lines.append(f"{k['name']} : {annotation(k['type'])}, default {k['default']!r}")
        lines.append(_indented(k["description"]))
        for name, meaning in k["choices"]:
            lines.append(_indented(f"``{name!r}``: {meaning}"))
        named = [p for p in split_alternatives(k["type"]) if p in _SHORTHANDS]
        shorthands += [p for p in named if p not in shorthands]
    for name in shorthands:
        article = "An" if name[0] in "AEIOU" else "A"
        lines.append(f"{article} {name} keyword: {_SHORTHANDS[name]}.")
    lines.append("An unknown keyword or a bad value raises InvalidInputError naming it.")
    return "\n".join(lines)


def install() -> None:
    """Sets ``__signature__`` and the keyword section of ``__doc__`` on every settings class."""
    for name, keywords in schema().items():
        cls = getattr(_rlcontrol, name)
        cls.__signature__ = signature(keywords)
        doc = (cls.__doc__ or "").rstrip()
        if f"\n{SECTION}\n" not in doc:
            cls.__doc__ = f"{doc}\n\n{section(keywords)}\n"

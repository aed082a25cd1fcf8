"""The keywords of the settings classes come from the library's settings structs: signatures,
docstrings and the type stubs are generated from them, and held to them here."""

import inspect
import sys
from pathlib import Path

import pytest

import rlcontrol
from rlcontrol import _keywords, _rlcontrol

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import stubgen  # noqa: E402

SCHEMA = _keywords.schema()


def settings_classes():
    """Every class of the package with the settings protocol (to_dict, replace)."""
    return sorted(
        name
        for name in rlcontrol.__all__
        if isinstance(getattr(rlcontrol, name), type)
        and hasattr(getattr(rlcontrol, name), "to_dict")
        and hasattr(getattr(rlcontrol, name), "replace")
    )


def test_every_settings_class_has_the_keywords_of_its_struct():
    assert sorted(SCHEMA) == settings_classes()
    with pytest.raises(rlcontrol.InvalidInputError, match="NoSuchClass"):
        _rlcontrol.settings_schema("NoSuchClass")


def test_every_keyword_has_a_type_and_a_description():
    for name, keywords in SCHEMA.items():
        for k in keywords:
            assert k["description"], f"{name}.{k['name']} has no doc comment in the library"
            assert k["type"] and "any" not in k["type"], f"{name}.{k['name']}: {k['type']}"
            assert set(k) == {"name", "default", "type", "description", "choices"}


@pytest.mark.parametrize("name", sorted(SCHEMA))
def test_signatures_are_the_keywords_with_the_library_defaults(name):
    cls = getattr(rlcontrol, name)
    signature = inspect.signature(cls)
    keywords = SCHEMA[name]
    assert list(signature.parameters) == [k["name"] for k in keywords]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in signature.parameters.values())
    defaults = cls().to_dict()
    assert list(defaults) == list(signature.parameters)
    for p in signature.parameters.values():
        assert p.default == defaults[p.name], p.name
    # The defaults given back as keywords are the default settings.
    assert cls(**{p.name: p.default for p in signature.parameters.values()}) == cls()


def test_the_signature_shows_the_library_defaults():
    shown = str(inspect.signature(rlcontrol.QIteration))
    assert shown.startswith("(*, tolerance=1e-09, stopping='residual', max_iterations=10000")
    assert "single_precision_gather=False" in shown
    assert "lambda_=0.9" in str(inspect.signature(rlcontrol.QLambda))
    assert "initial_policy=None" in str(inspect.signature(rlcontrol.McPolicyIteration))


@pytest.mark.parametrize("name", sorted(SCHEMA))
def test_docstrings_list_every_keyword_with_its_default_and_meaning(name):
    doc = getattr(rlcontrol, name).__doc__
    assert doc.count("\nKeywords\n--------\n") == 1
    assert "Keywords (defaults)" not in doc
    section = doc.split("\nKeywords\n--------\n", 1)[1]
    flat = " ".join(section.split())
    for k in SCHEMA[name]:
        assert f"{k['name']} : {_keywords.annotation(k['type'])}, default {k['default']!r}" in section
        assert " ".join(k["description"].split()) in flat


def test_docstring_of_a_learner_tells_the_shorthands():
    doc = rlcontrol.QLearning.__doc__
    assert "alpha : _Schedule, default {'kind': 'constant', 'value': 0.1}" in doc
    assert "A Schedule keyword: a number is the constant schedule" in doc
    assert "An Exploration keyword: a number is ε-greedy with that constant ε" in doc


def test_keywords_unknown_to_the_library_are_refused_by_name():
    with pytest.raises(rlcontrol.InvalidInputError, match="single_precision"):
        rlcontrol.QIteration(single_precision=True)
    assert rlcontrol.QIteration(single_precision_gather=True).single_precision_gather is True
    assert rlcontrol.McPolicyIteration(initial_policy=[0, 1]).initial_policy == [0, 1]


def test_annotations_of_type_summaries():
    assert _keywords.annotation("number") == "float"
    assert _keywords.annotation("integer | null") == "Optional[int]"
    assert _keywords.annotation('"rayon" | "sequential"') == "_Parallelism"
    assert _keywords.annotation('"q" | "v"') == 'Literal["q", "v"]'
    assert _keywords.annotation("[[number]]") == "Sequence[Sequence[float]]"
    assert _keywords.annotation('integer | "greedy"') == 'Union[int, Literal["greedy"]]'
    assert _keywords.annotation("Schedule") == "_Schedule"
    assert _keywords.annotation('"replacing" | "accumulating" | null') == (
        'Optional[Literal["replacing", "accumulating"]]'
    )


# The type stubs.


def test_the_stub_signatures_are_the_library_settings():
    found = stubgen.differences(stubgen.STUB.read_text(encoding="utf-8"), SCHEMA)
    assert not found, "\n".join(found + [f"regenerate with: {stubgen.COMMAND}"])


def test_the_stubs_are_what_the_generator_writes():
    text = stubgen.STUB.read_text(encoding="utf-8")
    assert stubgen.regenerate(text, SCHEMA) == text, f"regenerate with: {stubgen.COMMAND}"


def _without(text, line):
    assert text.count(line) == 1
    return text.replace(line, "")


def test_the_stub_check_catches_a_missing_keyword_an_unknown_one_and_a_wrong_default():
    text = stubgen.STUB.read_text(encoding="utf-8")
    missing = _without(text, "        single_precision_gather: bool = False,\n")
    assert stubgen.differences(missing, SCHEMA) == [
        "QIteration: the library's setting 'single_precision_gather' has no keyword in the stub"
    ]
    unknown = text.replace(
        "        single_precision_gather: bool = False,\n",
        "        single_precision_gather: bool = False,\n        single_precision: bool = False,\n",
    )
    assert stubgen.differences(unknown, SCHEMA) == [
        "QIteration: the stub's keyword 'single_precision' is no setting of the library"
    ]
    other = text.replace("        max_iterations: int = 10000,\n", "        max_iterations: int = 1000,\n", 1)
    assert stubgen.differences(other, SCHEMA) == [
        "QIteration: keyword 'max_iterations' defaults to 1000 in the stub, 10000 in the library"
    ]
    # The generator puts the keyword back.
    assert stubgen.regenerate(missing, SCHEMA) == text


def test_the_stubs_parse_with_every_class_once():
    import ast

    tree = ast.parse(stubgen.STUB.read_text(encoding="utf-8"))
    names = [node.name for node in tree.body if isinstance(node, ast.ClassDef)]
    assert len(names) == len(set(names))
    assert set(SCHEMA) <= set(names)


def stub_functions():
    """The module-level functions of the stub: name → ast.FunctionDef."""
    import ast

    tree = ast.parse((Path(rlcontrol.__file__).parent / "_rlcontrol.pyi").read_text())
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}


def test_every_function_of_the_extension_has_a_stub_with_its_defaults():
    import ast

    stubs = stub_functions()
    functions = [
        name
        for name in dir(_rlcontrol)
        if not name.startswith("_") and inspect.isbuiltin(getattr(_rlcontrol, name))
    ]
    assert functions
    for name in functions:
        assert name in stubs, f"{name} has no stub"
        runtime = inspect.signature(getattr(_rlcontrol, name))
        node = stubs[name]
        arguments = node.args
        stub_names = [a.arg for a in arguments.posonlyargs + arguments.args + arguments.kwonlyargs]
        given = [p for p in runtime.parameters.values() if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
        assert stub_names == [p.name for p in given], name
        # Defaults, by name: the positional ones align to the end, the keyword-only ones 1:1.
        positional = arguments.posonlyargs + arguments.args
        stub_defaults = dict(zip([a.arg for a in positional][len(positional) - len(arguments.defaults):], arguments.defaults))
        stub_defaults.update({a.arg: d for a, d in zip(arguments.kwonlyargs, arguments.kw_defaults) if d is not None})
        for p in given:
            if p.default is inspect.Parameter.empty:
                assert p.name not in stub_defaults, f"{name}({p.name}) has no default at run time"
            else:
                assert p.name in stub_defaults, f"{name}({p.name}={p.default!r}) has no default in the stub"
                assert ast.literal_eval(stub_defaults[p.name]) == p.default, f"{name}({p.name})"


def test_every_public_name_of_the_extension_is_in_the_stub():
    """The stub is complete: every class and function the extension module exports, and
    every public method and property of its classes, is declared in _rlcontrol.pyi."""
    import ast

    tree = ast.parse((Path(rlcontrol.__file__).parent / "_rlcontrol.pyi").read_text())
    declared = {node.name: node for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    declared.update(
        {t.id: node for node in tree.body if isinstance(node, ast.Assign) for t in node.targets if isinstance(t, ast.Name)}
    )
    missing = [name for name in dir(_rlcontrol) if not name.startswith("_") and name not in declared]
    assert not missing, f"not in the stub: {missing}"
    for name, node in declared.items():
        runtime = getattr(_rlcontrol, name, None)
        if not isinstance(node, ast.ClassDef) or not isinstance(runtime, type):
            continue
        members = {
            item.name for item in node.body if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef))
        } | {
            item.target.id for item in node.body if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name)
        }
        bases = [b.id for b in node.bases if isinstance(b, ast.Name)]
        while bases:
            base_node = declared.get(bases.pop())
            if isinstance(base_node, ast.ClassDef):
                members |= {i.name for i in base_node.body if isinstance(i, ast.FunctionDef)}
                members |= {i.target.id for i in base_node.body if isinstance(i, ast.AnnAssign) and isinstance(i.target, ast.Name)}
                bases += [b.id for b in base_node.bases if isinstance(b, ast.Name)]
        public = [m for m in vars(runtime) if not m.startswith("_")]
        absent = [m for m in public if m not in members]
        assert not absent, f"{name}: not in the stub: {absent}"


@pytest.mark.parametrize("name", sorted(SCHEMA))
def test_a_settings_repr_fits_100_columns_and_rebuilds_the_settings(name):
    settings = getattr(rlcontrol, name)()
    text = repr(settings)
    assert max(len(line) for line in text.splitlines()) <= 100, text
    assert eval(text, vars(rlcontrol)) == settings


def test_a_result_repr_fits_100_columns():
    robot = rlcontrol.systems.build("cleaning-robot")
    for result in (
        rlcontrol.QIteration().solve(robot),
        rlcontrol.PolicyIteration(record_q=True).solve(robot),
        rlcontrol.ValueIteration().solve(robot),
    ):
        text = repr(result)
        assert max(len(line) for line in text.splitlines()) <= 100, text

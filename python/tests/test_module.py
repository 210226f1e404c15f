"""The module itself: its version, and its type stubs (python/kdrrf-stubs/__init__.pyi) against the
bindings, name for name and parameter for parameter, so that the two cannot drift apart."""
import ast
import os
import re

import pytest

import kdrrf


def test_version_is_major_minor_patch():
    assert isinstance(kdrrf.__version__, str)
    assert re.fullmatch(r"\d+\.\d+\.\d+", kdrrf.__version__), kdrrf.__version__


@pytest.fixture
def stubs(source_dir):
    with open(os.path.join(source_dir, "python", "kdrrf-stubs", "__init__.pyi")) as f:
        return ast.parse(f.read())


def defined(body):
    """The names a module or class body of the stubs defines (imports are not definitions)."""
    names = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.setdefault(node.name, node)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            names.update((t.id, node) for t in node.targets if isinstance(t, ast.Name))
    return names


def parameters(function):
    """(positional [(name, default)], keyword-only [(name, default)]) without self; defaults as source."""
    a = function.args
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + [ast.unparse(d) for d in a.defaults]
    keyword = [(k.arg, d and ast.unparse(d)) for k, d in zip(a.kwonlyargs, a.kw_defaults)]
    return [(p.arg, d) for p, d in zip(positional, defaults) if p.arg != "self"], keyword


def binding_parameters(obj):
    """parameters() of a pybind11 function, read from the signature line its docstring starts with."""
    line = obj.__doc__.splitlines()[0]
    return parameters(ast.parse(f"def {line[:line.rindex(' -> ')]}: ...").body[0])


def is_property(function):
    return any(isinstance(d, ast.Name) and d.id == "property" or isinstance(d, ast.Attribute) and d.attr == "setter"
               for d in function.decorator_list)


def test_stubs_name_everything_the_module_defines(stubs):
    names = defined(stubs.body)
    public = {n for n in dir(kdrrf) if not n.startswith("_")} | {"__version__"}
    assert sorted(public - names.keys()) == []
    assert sorted(n for n in names if not hasattr(kdrrf, n)) == []


def test_stub_classes_name_every_member(stubs):
    for node in stubs.body:
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(kdrrf, node.name)
        members = defined(node.body)
        public = {n for n in vars(cls) if not n.startswith("_")}
        assert sorted(public - members.keys()) == [], node.name
        assert sorted(n for n in members if not hasattr(cls, n)) == [], node.name


def test_stub_signatures_match_the_bindings(stubs):
    functions = [(kdrrf, n) for n in stubs.body if isinstance(n, ast.FunctionDef)]
    for node in stubs.body:
        if isinstance(node, ast.ClassDef):
            cls = getattr(kdrrf, node.name)
            functions += [(cls, n) for n in node.body if isinstance(n, ast.FunctionDef) and not is_property(n)
                          and (not n.name.startswith("__") or n.name == "__init__")]
    assert len(functions) > 20
    for owner, function in functions:
        where = f"{getattr(owner, '__name__', owner)}.{function.name}"
        assert parameters(function) == binding_parameters(getattr(owner, function.name)), where

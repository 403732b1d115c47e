"""The type stubs name exactly what the compiled modules hold, and help() has something to say."""
import ast
import pathlib

import segue
from segue import _segue


def stub_names(path):
    tree = ast.parse(pathlib.Path(path).read_text())
    top, members, bases = set(), {}, {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            bases[node.name] = [b.id for b in node.bases if isinstance(b, ast.Name)]
            members[node.name] = {n.name if isinstance(n, ast.FunctionDef) else n.target.id for n in node.body
                                  if isinstance(n, ast.FunctionDef) or (isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name))}
    for cls in members:  # a stub class has its stub bases' members too
        for b in bases[cls]:
            members[cls] |= members.get(b, set())
    top = {t for t in top if not t.startswith("_")}
    return top, {c: m for c, m in members.items() if not c.startswith("_")}


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_stubs_match_the_module():
    here = pathlib.Path(segue.__file__).parent
    top, members = stub_names(here / "_segue.pyi")
    assert top == public(_segue), (top ^ public(_segue))
    for cls, names in members.items():
        if cls == "Error":
            continue
        want = public(getattr(_segue, cls))
        assert names - {"_repr_png_", "__init__", "__len__"} == want, (cls, names ^ want)
    top, _ = stub_names(here / "_render.pyi")
    from segue import _render

    assert top == public(_render)


def test_everything_public_has_a_docstring():
    for name in segue.__all__:
        obj = getattr(segue, name)
        assert (obj.__doc__ or "").strip(), name
    assert "segue.load" in segue.__doc__ and "segue.synth" in segue.__doc__


def test_every_stub_entry_has_a_docstring():
    """help() and editors show the stubs' docstrings: every function, method and property has one
    (7 of 74 had, issue 30). Constructors are described by their class."""
    here = pathlib.Path(segue.__file__).parent
    for stub in ("_segue.pyi", "_render.pyi"):
        tree = ast.parse((here / stub).read_text())
        bare = []

        def visit(body, owner):
            for node in body:
                if isinstance(node, ast.ClassDef):
                    if not ast.get_docstring(node):
                        bare.append(node.name)
                    visit(node.body, node.name + ".")
                elif isinstance(node, ast.FunctionDef) and not node.name.startswith("__") and not ast.get_docstring(node):
                    bare.append(owner + node.name)

        visit(tree.body, "")
        assert not bare, (stub, bare)


def test_the_module_namespace_holds_only_segue():
    """No helper module leaks into `segue.` (base64, os, struct, tempfile, zlib, builtins_open did)."""
    import types

    leaked = [n for n in dir(segue) if not n.startswith("_") and isinstance(getattr(segue, n), types.ModuleType)]
    assert leaked == [], leaked
    assert "builtins_open" not in dir(segue)


def test_a_path_is_taken_for_a_database_and_anything_else_is_a_clear_type_error(sample_db):
    import pytest

    clip, report = segue.synth(sample_db.path, seconds=1)
    assert len(clip) == 30 and report["inputs"]["database"] == sample_db.path
    with pytest.raises(TypeError, match="segue.Database or the path"):
        segue.synth(42, seconds=1)

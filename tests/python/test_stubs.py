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

#!/usr/bin/env python3
"""Checks every #include in include/, src/ and apps/ against the layer matrix of docs/architecture.md.

The matrix is written once, in the doc, between '<!-- layers -->' and '<!-- /layers -->': one table
row per module, `| module | what it may include |`, the second cell a space-separated list of
modules (its own included). A module is a folder under include/segue/ and src/ (src/io/detail/ is
part of io); apps/cli and apps/viewer are modules too. A row may instead name one file
(apps/viewer/viewer.cpp): that file follows its own row, not its module's. Rows may also name
third-party headers a module may use (`<GL/...>`); headers listed under any row are forbidden
everywhere else.

  tests/check_layers.py [REPO_ROOT]   exit 0 when every include is allowed, 1 with a list otherwise
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
doc = (root / "docs/architecture.md").read_text()
m = re.search(r"<!-- layers -->(.*?)<!-- /layers -->", doc, re.S)
if not m:
    sys.exit("docs/architecture.md: no '<!-- layers -->' table")
allowed, system = {}, {}
for line in m.group(1).splitlines():
    cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
    if len(cells) < 2 or not cells[0] or cells[0].startswith("-") or cells[0] == "module":
        continue
    words = cells[1].replace("`", "").split()
    allowed[cells[0]] = {w for w in words if not w.startswith("<")}
    system[cells[0]] = {w.strip("<>") for w in words if w.startswith("<")}
guarded = set().union(*system.values())  # system header prefixes only their modules may use


def module_of(path):
    rel = path.relative_to(root).parts
    if rel[0] == "include":
        return rel[2]
    if rel[0] == "src":
        return rel[1]
    if rel[0] == "apps":
        return "apps/" + rel[1]
    return None


problems, checked = [], 0
for top in ("include", "src", "apps"):
    for path in sorted((root / top).rglob("*")):
        if path.suffix not in (".h", ".cpp") or not path.is_file():
            continue
        mod = module_of(path)
        own = str(path.relative_to(root))
        if own in allowed:  # a row of its own
            mod = own
        if mod not in allowed:
            problems.append(f"{path.relative_to(root)}: module '{mod}' is not in the layer table")
            continue
        for n, text in enumerate(path.read_text().splitlines(), 1):
            inc = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', text)
            if not inc:
                continue
            checked += 1
            name = inc.group(2)
            where = f"{path.relative_to(root)}:{n}"
            if inc.group(1) == '"' and name.startswith("segue/"):
                target = name.split("/")[1]
                if target not in allowed[mod]:
                    problems.append(f"{where}: {mod} may not include {name} (allowed: {' '.join(sorted(allowed[mod]))})")
            elif inc.group(1) == '"' and mod.startswith("apps/") and not name.startswith("segue/") and "/" in name and not (path.parent / name).exists():
                problems.append(f"{where}: apps use only the public API, not {name}")
            elif inc.group(1) == "<":
                for g in guarded:
                    if name.startswith(g) and g not in system[mod]:
                        problems.append(f"{where}: <{name}> is used only by {' '.join(sorted(k for k, v in system.items() if g in v))}")
for p in problems:
    print(p)
print(f"layers: {checked} includes in {len(allowed)} modules checked, {len(problems)} forbidden")
sys.exit(1 if problems else 0)

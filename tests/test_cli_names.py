#!/usr/bin/env python3
"""One name per idea: docs/cli.md's "Names" table against every command's --help.

- each command the table lists for an idea shows that idea's flag in its --help;
- no --help shows an older or competing spelling (hidden aliases stay hidden);
- every option that takes a value shows its default (CLI11's "=VALUE", from the code's own
  variables), is required, or says in its text what happens when it is not given;
- no help, doc or source text says "the seed" (the project's internal name for the 2003 thesis;
  docs/references.md names it).
Usage: test_cli_names.py SEGUE REPO_ROOT
"""
import pathlib
import re
import subprocess
import sys

segue, root = sys.argv[1], pathlib.Path(sys.argv[2])
doc = (root / "docs" / "cli.md").read_text()
names = re.search(r"^## Names\n(.*?)(?=^## )", doc, re.S | re.M)
assert names, "docs/cli.md has no '## Names' section"
rows = [r for r in names.group(1).splitlines() if r.startswith("| ") and not r.startswith("| idea") and not r.startswith("|---")]
assert len(rows) >= 8, f"the Names table has {len(rows)} rows"

top = subprocess.run([segue, "--help"], capture_output=True, text=True).stdout
commands = re.findall(r"^  ([a-z]+)\s", top.split("Subcommands:")[-1], re.M)
commands = [c for c in commands if c != "archive"] + ["archive index", "archive list"]


def help_of(cmd):
    r = subprocess.run([segue, *cmd.split(), "--help"], capture_output=True, text=True)
    return r.stdout if r.returncode == 0 else None


def options(text):
    """(spec, description) per option line; a description may sit on the next line."""
    out, lines = [], text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^  (-[^ ].*?)(?:\s{2,}(.*))?$", line)
        if not m:
            continue
        desc = m.group(2) or (lines[i + 1].strip() if i + 1 < len(lines) else "")
        out.append((m.group(1), desc))
    return out


helps = {c: help_of(c) for c in commands}
bad, checked = [], 0
# 1. Each idea's flag in each command listed for it.
for r in rows:
    cells = [c.strip() for c in re.split(r"(?<!\\)\|", r.strip().strip("|"))]
    idea, flag_cell, cmds = cells[0], cells[1], cells[2]
    flag = re.search(r"(--[a-z][a-z0-9-]*)", flag_cell).group(1)
    for c in [x.strip() for x in cmds.split(",")]:
        h = helps.get(c)
        if h is None:
            if c in ("render", "view"):
                continue  # built without GL: skipped
            bad.append(f"the Names table lists '{c}' for {idea}, and segue {c} --help does not run")
            continue
        flags = {f for spec, _ in options(h) for f in re.findall(r"--[a-z][a-z0-9-]*", spec)}
        if flag not in flags:
            bad.append(f"segue {c}: {idea} should be {flag} (docs/cli.md, Names), --help shows {sorted(flags)}")
        checked += 1
# 2. No competing spellings in sight.
competing = {"--to": "--skeleton or --out", "--output": "--out", "--target": "--skeleton", "--crop": "--no-crop", "--dest": "--out", "--rate": "--fps",
             "--frame-rate": "--fps", "--resolution": "--size", "--random-seed": "--seed", "--min-probability": "--threshold", "--threads": "--jobs"}
for c, h in helps.items():
    if h is None:
        continue
    for spec, _ in options(h):
        for f in re.findall(r"--[a-z][a-z0-9-]*", spec):
            if f in competing:
                bad.append(f"segue {c}: --help shows {f}; the name for that idea is {competing[f]}")
# 3. Defaults shown. Options whose absence means "none" or "from the data", and say so.
says_default = re.compile(r"default|not given|without it|\(0: |0: all|only|also|write|retarget the output|old name|implies|required", re.I)
for c, h in helps.items():
    if h is None:
        continue
    for spec, desc in options(h):
        if not re.search(r"\b(TEXT|INT|UINT|FLOAT)\b", spec):
            continue  # a flag
        if "=" in spec or "REQUIRED" in spec or says_default.search(desc):
            continue
        bad.append(f"segue {c}: {spec.split()[0]} shows no default and does not say what happens without it")
# 4. "the seed" nowhere a user (or a contributor) reads.
texts = [("segue --help", top)] + [(f"segue {c} --help", h) for c, h in helps.items() if h]
for p in [root / "README.md", *sorted((root / "docs").rglob("*.md")), *sorted((root / "apps").rglob("*.[ch]*")), *sorted((root / "src").rglob("*.[ch]*")),
          *sorted((root / "include").rglob("*.h"))]:
    texts.append((str(p.relative_to(root)), p.read_text(errors="replace")))
for where, t in texts:
    for m in re.finditer(r"the seed\b", t, re.I):
        bad.append(f"{where}: says '{t[max(0, m.start() - 30):m.end() + 20]}' (name the 2003 thesis, docs/references.md, or the feature)")
for b in bad:
    print(b)
print(f"cli names: {len(rows)} ideas, {checked} command flags checked, {len(helps)} helps, {len(bad)} problems")
sys.exit(1 if bad else 0)

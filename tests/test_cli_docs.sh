#!/usr/bin/env bash
# docs/cli.md and every command's --help name the same flags: each flag a command's --help lists
# is in that command's section of the page, and each flag the section names is one the command
# has. Commands the build lacks (render, view without GL) are skipped with a note.
set -euo pipefail
segue=${1:?usage: test_cli_docs.sh SEGUE DOCS_CLI_MD}
doc=${2:?}
python3 - "$segue" "$doc" <<'PY'
import re, subprocess, sys
segue, doc = sys.argv[1], open(sys.argv[2]).read()
sections = dict((m.group(1), m.group(2)) for m in re.finditer(r"^## segue ([a-z ]+)\n(.*?)(?=^## |\Z)", doc, re.S | re.M))
top = subprocess.run([segue, "--help"], capture_output=True, text=True).stdout
listed = set(re.findall(r"^  ([a-z]+)\s", top.split("Subcommands:")[-1], re.M))
bad, checked = [], 0
for name, text in sections.items():
    cmd = name.split()
    if cmd[0] not in listed:
        bad.append(f"docs/cli.md has a section for '{name}', which `segue --help` does not list")
        continue
    r = subprocess.run([segue, *cmd, "--help"], capture_output=True, text=True)
    if r.returncode != 0:
        print(f"skipped: segue {name} --help exited {r.returncode} ({r.stderr.strip()[:100]})")
        continue
    helped = set()
    for line in r.stdout.splitlines():  # an option line: "  -o,--out TEXT  ..." or "  --crop,--no-crop{false}  ..."
        if re.match(r"\s+-", line):
            helped |= set(re.findall(r"--[a-z][a-z0-9-]*", re.split(r"(?<=\S)\s{2,}", line.strip(), maxsplit=1)[0] + " "))
    helped -= {"--help"}
    text = re.sub(r"mpirun .*? segue ", "segue ", text)  # mpirun's own flags are not segue's
    named = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text))
    for f in sorted(helped - named):
        bad.append(f"segue {name}: {f} is in --help but not in docs/cli.md")
    for f in sorted(named - helped):
        bad.append(f"segue {name}: docs/cli.md names {f}, which --help does not list")
    checked += 1
for c in sorted(listed - {n.split()[0] for n in sections}):
    bad.append(f"segue {c} has no section in docs/cli.md")
for b in bad:
    print(b)
print(f"cli docs: {checked} commands checked, {len(bad)} differences")
sys.exit(1 if bad else 0)
PY

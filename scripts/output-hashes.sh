#!/usr/bin/env bash
# Fingerprints of what segue writes, for refactors that must not change behaviour: run it with the
# binary before and after, and diff the two lists.
#   scripts/output-hashes.sh build/release/segue [WORK_DIR] > hashes.txt
# Covers the demo's outputs on the built-in samples (BVH, glTF, SVG, JSON reports, PNG renders), and
# every table of databases built from the samples and from the shared Bandai dataset-2 set (when
# ../shared is there). Database files are hashed table by table (rows in primary-key order), not as
# bytes: SQLite's page layout may differ while the contents are the same. Timing fields in JSON
# reports (seconds_taken, planning_seconds, step_ms_*: measured, not computed) are dropped before hashing.
set -euo pipefail
segue=$(realpath "${1:?usage: output-hashes.sh SEGUE [WORK_DIR]}")
work=${2:-$(mktemp -d)}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"
cd "$work"

tables() {  # DB: one line per table, the hash of its rows
  python3 - "$1" <<'PY'
import hashlib, sqlite3, sys
db = sqlite3.connect(sys.argv[1])
for (name,) in db.execute("select name from sqlite_master where type='table' order by name"):
    h = hashlib.sha256()
    for row in sorted(repr(r) for r in db.execute(f'select * from "{name}"')):
        h.update(row.encode())
    print(f"{h.hexdigest()[:16]}  {sys.argv[1]}:{name}")
PY
}
json_hash() {  # FILE: the hash of its JSON without measured times
  python3 - "$1" <<'PY'
import hashlib, json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in ('seconds_taken', 'planning_seconds', 'step_ms_max', 'step_ms_mean')}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(f"{hashlib.sha256(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True).encode()).hexdigest()[:16]}  {sys.argv[1]}")
PY
}

"$segue" sample samples >/dev/null
"$segue" info --json samples/*.bvh >samples.json
"$segue" build motion.db samples >/dev/null
"$segue" synth motion.db --out random_walk.bvh --seconds 30 --seed 1 --report random_walk.json >/dev/null
"$segue" synth motion.db --out feet.bvh --seconds 20 --seed 3 --fix-feet --report feet.json >/dev/null
"$segue" synth motion.db --out s_curve.bvh --mode path --path-shape s:10 --clip walk --fix-feet --report s_curve.json >/dev/null
printf '0 0 1.3\n4 90 1.3\n8 -135 3.0\n' >steer.txt
"$segue" synth motion.db --out steered.bvh --mode steer --steer steer.txt --seconds 12 --clip walk --report steered.json >/dev/null
"$segue" synth motion.db --out base.bvh --mode base --clip run --report base.json >/dev/null
# A plan through the first option at walk frame 30 (whatever the database offers there).
to=$("$segue" transitions motion.db --clip walk --frame 30 --json | python3 -c "import json, sys; t = json.load(sys.stdin)[0]; print(t['clip'], t['frame'])")
printf '{"transitions": [{"from_clip": "walk", "from_frame": 30, "to_clip": "%s", "to_frame": %s}]}\n' $to >plan.json
"$segue" synth motion.db --out plan.bvh --mode plan --plan plan.json --seconds 8 --report plan.json.report >/dev/null
"$segue" retarget samples/walk.bvh walk_canonical.bvh >/dev/null 2>&1
"$segue" export s_curve.bvh --to s_curve.glb >/dev/null
"$segue" plot motion.db --kind matrix --out matrix.svg >/dev/null
if "$segue" render --help >/dev/null 2>&1; then
  "$segue" render s_curve.bvh --out s_curve.png --frames 150 --size 480x270 --camera fixed >/dev/null
  "$segue" render random_walk.bvh --out walk.png --frames 40 --size 320x180 >/dev/null
fi
shared=$root/../shared/data/mocap/bandai-namco
if [ -d "$shared" ]; then
  "$segue" build bandai.db "$shared"/dataset-2_*.bvh >/dev/null
  tables bandai.db
fi
tables motion.db
for f in samples.json random_walk.json feet.json s_curve.json steered.json base.json plan.json.report; do json_hash "$f"; done
sha256sum samples/*.bvh random_walk.bvh feet.bvh s_curve.bvh steered.bvh base.bvh plan.bvh walk_canonical.bvh s_curve.glb matrix.svg $(ls *.png 2>/dev/null) |
  awk '{print substr($1, 1, 16) "  " $2}'

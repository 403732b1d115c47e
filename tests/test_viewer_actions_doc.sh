#!/usr/bin/env bash
# docs/viewer.md's list of script actions is the viewer's own table (segue view --list-actions).
set -euo pipefail
segue=${1:?usage: test_viewer_actions_doc.sh SEGUE DOCS_VIEWER_MD}
doc=${2:?}
if ! table=$("$segue" view --list-actions 2>/dev/null); then echo "skipped: segue built without the viewer"; exit 77; fi
documented=$(awk '/<!-- actions -->/{on=1; next} /<!-- \/actions -->/{on=0} on' "$doc")
if [ "$table" != "$documented" ]; then
  echo "FAIL: docs/viewer.md's actions differ from segue view --list-actions:"
  diff <(echo "$documented") <(echo "$table") || true
  exit 1
fi
echo "ok: $(grep -c '^| `' <<<"$table") actions documented as the viewer has them"

#!/bin/sh
# Every C++ file of the project as clang-format writes it with .clang-format (which pins the
# style to clang-format 14's, Debian 12's: other versions format some lines differently, so they
# skip with 77). Prints each file that would change and exits 1; `clang-format -i FILE` fixes one.
#   tests/check_format.sh REPO_ROOT
root=${1:-$(dirname "$0")/..}
cd "$root" || exit 2
cf=$(command -v clang-format-14 || command -v clang-format) || { echo "skipped: clang-format not found (Debian: clang-format)"; exit 77; }
case "$($cf --version)" in
  *"version 14."*) ;;
  *) echo "skipped: $($cf --version) is not clang-format 14"; exit 77 ;;
esac
bad=0
for f in $(git ls-files 'src/*.cpp' 'src/*.h' 'include/*.h' 'apps/*.cpp' 'apps/*.h' 'tests/*.cpp' 'tests/*.h' 'benchmarks/*.cpp' 'benchmarks/*.h' 'fuzz/*.cpp' 2>/dev/null || find src include apps tests benchmarks fuzz -name '*.cpp' -o -name '*.h'); do
  if ! $cf --style=file --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "$f: clang-format would change it (clang-format -i $f)"
    bad=$((bad + 1))
  fi
done
echo "format: $bad files would change"
[ "$bad" -eq 0 ]

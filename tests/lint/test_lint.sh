#!/usr/bin/env bash
# Issue 17 item 3: no function in onboard/, firmware/ or sim/ longer than 100 lines or with a
# cyclomatic complexity over 30, as measured by lizard. Run by `make lint` and by ctest (test_lint).
# Usage: test_lint.sh [LIZARD]   (LIZARD: the program found at configure time, optional)
set -euo pipefail
SRC=${POLIBOT_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
LIMITS=(-C 30 -L 100 -w)
DIRS=(onboard firmware sim)

lizard_cmd=()
if [ -n "${1:-}" ] && [ -x "$1" ]; then
  lizard_cmd=("$1")
elif command -v lizard >/dev/null 2>&1; then
  lizard_cmd=(lizard)
elif "${PYTHON:-python3}" -c "import lizard" 2>/dev/null; then
  # tools/install_deps.sh checks the Python module; a pip --user install may leave the script
  # off PATH, so run the module.
  lizard_cmd=("${PYTHON:-python3}" -m lizard)
else
  echo "FAIL: lizard is not installed, so the function length/complexity lint (issue 17) cannot" >&2
  echo "      run. Install it with 'make deps' (tools/install_deps.sh: pip install lizard)." >&2
  exit 1
fi

cd "$SRC"
echo "lint: ${lizard_cmd[*]} ${LIMITS[*]} ${DIRS[*]}"
if ! "${lizard_cmd[@]}" "${LIMITS[@]}" "${DIRS[@]}"; then
  echo "FAIL: the functions above exceed 100 lines or cyclomatic complexity 30: split them into" >&2
  echo "      named phase functions (see issue 17)." >&2
  exit 1
fi
echo "lint: OK (no function over 100 lines or CCN 30 in ${DIRS[*]})"

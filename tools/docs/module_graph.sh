#!/usr/bin/env bash
# Regenerates docs/module_graph.png (docs/ARCHITECTURE.md) from CMake's own target graph:
#   cmake --graphviz -> polibot_* libraries and the stack's processes, grouped by folder
#   (module_graph_filter.py) -> transitive reduction (tred) -> dot -Tpng.
#   tools/docs/module_graph.sh [BUILD_DIR] [OUT_PNG]     (defaults: build, docs/module_graph.png)
# Re-runs CMake's configure step in BUILD_DIR (nothing is built). Needs graphviz (make deps).
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
png="${2:-$src/docs/module_graph.png}"
for t in dot tred; do
  command -v "$t" >/dev/null || { echo "module_graph.sh: '$t' not found: install graphviz (make deps)" >&2; exit 2; }
done
mkdir -p "$build/graph"
cmake -S "$src" -B "$build" --graphviz="$build/graph/polibot.dot" >"$build/graph/cmake.log" 2>&1 ||
  { cat "$build/graph/cmake.log" >&2; exit 1; }
python3 "$src/tools/docs/module_graph_filter.py" "$src" "$build/graph/polibot.dot" "$build/graph/modules.dot"
tred "$build/graph/modules.dot" >"$build/graph/modules_reduced.dot"
dot -Tpng -Gdpi=90 "$build/graph/modules_reduced.dot" -o "$png"
echo "module_graph.sh: wrote $png"

#!/bin/sh
# polibot-sim --print-planner-params / --print-terrain-files (for bash tools such as
# make_stack.sh): a scenario's planner_params as an absolute path or an empty line, by file and by
# shipped name; the dtm terrain's map files; exit 0 without running anything.
set -eu
sim="$POLIBOT_BUILD_DIR/bin/polibot-sim"
fx="$POLIBOT_SOURCE_DIR/tests/fixtures/site"
fail() { echo "FAIL: $*"; exit 1; }
got="$(cd "$fx/.." && "$sim" --scenario site/site_flat.yaml --print-planner-params)"
[ "$got" = "$(cd "$fx" && pwd)/planner_site.yaml" ] || fail "site_flat by relative file: '$got'"
lines="$("$sim" --scenario flat --print-planner-params | wc -l)"
got="$("$sim" --scenario flat --print-planner-params)"
[ "$lines" = 1 ] && [ -z "$got" ] || fail "shipped flat: '$got' ($lines lines), want one empty line"
got="$("$sim" --print-terrain-files --scenario "$fx/site_dtm.yaml")"
want="$fx/maps/site_dtm.tif
\${POLIBOT_MAP_DIR}/site_materials.tif"
[ "$got" = "$want" ] || fail "terrain files: '$got'"
got="$("$sim" --print-terrain-files --scenario "$fx/site_flat.yaml" | wc -l)"
[ "$got" = 2 ] || fail "flat terrain: want two empty lines, got $got lines"
echo "PASS: planner_params and terrain files printed"

#!/bin/bash
# The installed package, as a project outside the tree uses it (issue 29): install pkm-cell into
# a fresh prefix, build examples/goal_client against that prefix alone, and let it move an
# open-ended cell: every goal succeeds (exit 0), the cell ends as asked (ok), the tracking is
# reported.
#   installed_package_test.sh BUILD_DIR SOURCE_DIR PKMCTL SCENARIO DOMAIN
set -euo pipefail
build=$1 source=$2 pkmctl=$3 scenario=$4 domain=$5
work=$(mktemp -d "${TMPDIR:-/tmp}/installed-XXXXXX")
launch=
finish() {
  [ -n "$launch" ] && kill -INT "$launch" 2>/dev/null && wait "$launch" || true
  rm -rf "$work"
}
trap finish EXIT
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" || fail "install: $(tail -5 "$work/install.log")"
cmake -S "$source/examples/goal_client" -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" 2>&1 || fail "configure: $(cat "$work/configure.log")"
grep -q "^pkm_cell_DIR:PATH=$work/prefix/lib/cmake/pkm_cell$" "$work/example/CMakeCache.txt" ||
  fail "the example did not find the installed package: $(grep pkm_cell_DIR "$work/example/CMakeCache.txt")"
! grep -rq "$build" "$work/example/CMakeCache.txt" "$work/example/CMakeFiles/goal_client.dir/flags.make" ||
  fail "the example's build names the build tree"
cmake --build "$work/example" -j2 > "$work/build.log" 2>&1 || fail "build: $(tail -30 "$work/build.log")"
echo "[figure] example built against $work/prefix"

cd "$work"
"$pkmctl" launch --scenario "$scenario" --domain "$domain" --json > launch.json 2> launch.err &
launch=$!
# Up (its trajectory node running) before the client's own wait starts: on a loaded machine the
# nodes take a while.
"$pkmctl" status --domain "$domain" --prefix cell/ --node trajectory --wait 120 > status.out 2>&1 ||
  fail "the cell did not come up: $(cat status.out launch.err)"
status=0
"$work/example/goal_client" --domain "$domain" --picks 3 > client.out 2>&1 || status=$?
cat client.out
[ "$status" = 0 ] || fail "goal_client exited $status"
[ "$(grep -c ': succeeded in cycles' client.out)" = 7 ] || fail "expected 7 goals succeeded"
grep -q "^all goals succeeded$" client.out || fail "no final line"
sleep 0.5
kill -INT "$launch"
status=0
wait "$launch" || status=$?
launch=
[ "$status" = 0 ] || fail "the cell's launch exited $status: $(cat launch.json launch.err)"
python3 - launch.json <<'PY'
import json, sys
text = open(sys.argv[1]).read()
report = json.loads(text[text.index('{'):])
assert report["ok"] is True and report["open_ended"] is True, text
plant = report["plant"]
print("[figure] 7 goals from the example client: %d cycles, RMSE_T %.4f mm, missed %d" %
      (plant["samples"], plant["rmse_translation_mm"], plant["missed_commands"]))
assert plant["rmse_translation_mm"] < 1.0, plant
PY

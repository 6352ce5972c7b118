#!/bin/bash
# The installed package, as a project outside the tree uses it: install pkm-cell into a fresh
# prefix; build examples/controller_plugin against that prefix alone, run its own test, and run
# its law with pkmctl sim, then in cells (issue 30): that plugin file swapped into a moving
# lockstep cell and back, bumpless and equal to the bit in two runs, and a lockstep cell with it
# active from the start equal to the in-process run per sample (the system tests' own checks,
# given this plugin: $PKM_MY_PD_PLUGIN); build examples/goal_client the same way and let it move
# an open-ended cell: every goal succeeds (exit 0), the cell ends as asked (ok), the tracking is
# reported (issue 29).
#   installed_package_test.sh BUILD_DIR SOURCE_DIR PKMCTL SCENARIO DOMAIN SUPERVISOR_TEST CELL_TEST
set -euo pipefail
build=$1 source=$2 pkmctl=$3 scenario=$4 domain=$5 supervisor_test=$6 cell_test=$7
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

# One's own law, as a plugin.
cmake -S "$source/examples/controller_plugin" -B "$work/plugin" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/plugin_configure.log" 2>&1 ||
  fail "plugin configure: $(cat "$work/plugin_configure.log")"
grep -q "^pkm_cell_DIR:PATH=$work/prefix/lib/cmake/pkm_cell$" "$work/plugin/CMakeCache.txt" ||
  fail "the plugin did not find the installed package"
cmake --build "$work/plugin" -j2 > "$work/plugin_build.log" 2>&1 ||
  fail "plugin build: $(tail -30 "$work/plugin_build.log")"
ctest --test-dir "$work/plugin" --output-on-failure > "$work/plugin_test.log" 2>&1 ||
  fail "the plugin's own test: $(cat "$work/plugin_test.log")"
PKM_PLUGIN_PATH="$work/plugin" "$pkmctl" sim "$source/examples/controller_plugin/delta_my_pd.pbtxt" \
  --json > "$work/plugin_sim.json" 2>&1 || fail "pkmctl sim with the plugin: $(cat "$work/plugin_sim.json")"
python3 - "$work/plugin_sim.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
c = r["controllers"][0] if "controllers" in r else r
print("[figure] plugin law my_pd in pkmctl sim: RMSE_T %.4f mm" % c["rmse_translation_mm"])
assert 0 < c["rmse_translation_mm"] < 5, c
PY
[ $? = 0 ] || fail "the plugin's run: $(cat "$work/plugin_sim.json")"
# The same file in cells: the system tests' swap (bumpless, two runs equal) and in-process check.
for t in "$supervisor_test Supervisor.APluginLawIsSwappedIntoAMovingCellAndBackBumplessly" \
         "$cell_test DistributedCell.APluginLawEqualsInProcess"; do
  set -- $t
  PKM_MY_PD_PLUGIN="$work/plugin/libmy_pd.so" "$1" --gtest_filter="$2" > "$work/cell_run.log" 2>&1 ||
    fail "$2 with the plugin built against the prefix: $(tail -40 "$work/cell_run.log")"
  grep -q "^\[figure\] the plugin: $work/plugin/libmy_pd.so$" "$work/cell_run.log" ||
    fail "$2 did not load the prefix's plugin: $(grep figure "$work/cell_run.log")"
  grep "^\[figure\]" "$work/cell_run.log" | grep -v "the plugin:" | sed "s/^/  ($2) /"
done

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

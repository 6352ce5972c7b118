#!/bin/bash
# A cell that stays up, for an hour of its own time (issue 29): an open-ended Delta cell in
# lockstep through the real processes, moved by examples/goal_client (pick, place, … home) until
# the plant has run SIM_SECONDS, its recording split into files of 256 MiB. It prints each
# node's resident memory at the start (after the first thousand goals' worth of warm-up: the
# first client run) and at the end, the goals sent, the recording's files (each checked by
# $MCAP_CHECK --summary when set: a reader like Foxglove's), and the launch's end (ok, stop).
#   bench/soak_goals.sh [SIM_SECONDS=3600]     env: BUILD=build DOMAIN=230 KEEP=1 (keep the run)
# Not a test: about 10 minutes of wall time and ~7 GB of recording per simulated hour.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
sim_s=${1:-3600}
domain=${DOMAIN:-230}
pkmctl=$build/apps/pkmctl/pkmctl
client=$build/examples/goal_client/goal_client
work=$(mktemp -d "${TMPDIR:-/tmp}/soak-XXXXXX")
graph=$work/graph.pbtxt
cat > "$graph" <<GRAPH
scenario_file: "$root/scenarios/test/data/hold_delta.pbtxt"
dds { domain: $domain prefix: "soak/" }
logger { max_file_bytes: 268435456 }
GRAPH
cd "$work"
"$pkmctl" launch "$graph" --json --no-report > launch.json 2> launch.err &
launch=$!
trap '[ -n "$launch" ] && kill -INT $launch 2>/dev/null; [ -z "${KEEP:-}" ] && rm -rf "$work"' EXIT

# The plant's cycle as the last goal's end says it (the cycle it succeeded at). Not from
# `pkmctl status`: after an hour of this run a newly joined reader was given a plant status
# 565 s old, again and again (LIMITS.md), and the loop never ended.
last_cycle=0
plant_cycle() { echo "$last_cycle"; }
# node kB: the resident memory of each of the cell's node processes.
resident() {
  for pid in $(pgrep -P "$launch"); do
    node=$(tr '\0' ' ' < /proc/$pid/cmdline | grep -o -- '--node [^ ]*' | cut -d' ' -f2)
    echo "$node $(awk '/^VmRSS/ {print $2}' /proc/$pid/status)"
  done | sort
}

goals=0 runs=0 start_rss=""
while :; do
  cycle=$(plant_cycle)
  [ "$cycle" -ge $((sim_s * 1000)) ] && break
  "$client" --domain "$domain" --prefix soak/ --picks 50 > client.out 2>&1 ||
    { cat client.out; echo "soak: a goal did not succeed after $goals goals"; exit 1; }
  goals=$((goals + $(grep -c ': succeeded in cycles' client.out)))
  runs=$((runs + 1))
  last_cycle=$(grep -o 'succeeded in cycles [0-9]*-[0-9]*' client.out | tail -1 | cut -d- -f2)
  [ -z "$start_rss" ] && start_rss=$(resident) && start_cycle=$(plant_cycle)
  printf 'soak: %d goals, plant at cycle %s (%.0f s simulated)\n' "$goals" "$last_cycle" \
    "$(echo "$last_cycle / 1000" | bc -l)"
done
end_rss=$(resident)
end_cycle=$(plant_cycle)
kill -INT $launch
status=0
wait $launch || status=$?
launch=
echo "== resident memory (kB): at cycle $start_cycle, at cycle $end_cycle, change"
join <(echo "$start_rss") <(echo "$end_rss") | awk '{printf "%-14s %8d %8d %+7d\n", $1, $2, $3, $3 - $2}'
echo "== $goals goals in $runs client runs"
echo "== recording"
files=$(python3 -c 'import json,sys; t=open(sys.argv[1]).read(); print(json.loads(t[t.index("{"):])["run_dir"])' launch.json)
ls -l "$files"/*.mcap | awk '{print $5, $9}'
if [ -n "${MCAP_CHECK:-}" ]; then
  for f in "$files"/*.mcap; do "$MCAP_CHECK" "$f" --summary > /dev/null && echo "readable: $(basename "$f")" || echo "NOT READABLE: $f"; done
fi
echo "== launch exit $status"
python3 - launch.json <<'PY'
import json, sys
t = open(sys.argv[1]).read(); r = json.loads(t[t.index('{'):])
p = r["plant"] or {}
print("ok %s, stop %s, plant: %s cycles, RMSE_T %s mm, missed %s" % (r["ok"], (r["stop"] or {}).get("text"),
      p.get("samples"), p.get("rmse_translation_mm"), p.get("missed_commands")))
PY

#!/usr/bin/env bash
# How long an active controller goes silent while a standby answers, on this host: the figure the
# realtime failover default (failover_after_cycles, idl/graph.proto) is chosen from. A benchmark,
# not a test. Runs RUNS (default 5) fault-free realtime launches of a graph with a hot standby,
# with failover_after_cycles raised to effort_deadline_cycles − 1 so that no failover cuts an
# episode short, and prints per run and in all what the supervisor measured (SilenceHistogram:
# episodes in which the active controller fell ≥ 2 states behind while a standby answered newer
# ones, the first second of the clocked run apart) in cycles and in ms.
# With FLOOD=1 a `pkmctl status` runs every 100 ms through each run: a participant joining the
# domain ten times a second, as the tests' status polls and an operator's tools do.
# Usage: bench/failover_stalls.sh [GRAPH.pbtxt]   (default deploy/graphs/exp6_delta_failover.pbtxt)
# Environment: RUNS=5, BUILD_DIR=build, FLOOD=0.
set -euo pipefail
cd "$(dirname "$0")/.."
source_graph=$(realpath "${1:-deploy/graphs/exp6_delta_failover.pbtxt}")
runs=${RUNS:-5}
bin=$(realpath "${BUILD_DIR:-build}")
pkmctl=$bin/apps/pkmctl/pkmctl
work=$(mktemp -d)
trap 'rm -rf "$work"; [[ -n "${flood_pid:-}" ]] && kill "$flood_pid" 2>/dev/null || true' EXIT
# The graph with failover_after_cycles = effort_deadline_cycles - 1 (scenario path made absolute).
graph=$work/graph.pbtxt
python3 - "$source_graph" "$graph" <<'PY'
import os, re, sys
src, dst = sys.argv[1], sys.argv[2]
g = open(src).read()
g = re.sub(r'scenario_file:\s*"([^"]+)"',
           lambda m: 'scenario_file: "%s"' % os.path.normpath(os.path.join(os.path.dirname(src), m.group(1))), g)
d = int(re.search(r'effort_deadline_cycles:\s*(\d+)', g).group(1))
g = re.sub(r'failover_after_cycles:\s*\d+\s*', '', g)
g = g.replace('effort_deadline_cycles: %d' % d, 'effort_deadline_cycles: %d failover_after_cycles: %d' % (d, d - 1), 1)
open(dst, 'w').write(g)
PY
echo "graph: $source_graph, failover_after_cycles raised to effort_deadline_cycles - 1, FLOOD=${FLOOD:-0}"
for i in $(seq 1 "$runs"); do
  if [[ "${FLOOD:-0}" == 1 ]]; then
    (while true; do "$pkmctl" status --graph "$graph" --json >/dev/null 2>&1 || true; sleep 0.1; done) &
    flood_pid=$!
  fi
  "$pkmctl" launch "$graph" --mode realtime --json --no-report > "$work/rt$i.json" 2> "$work/rt$i.log" || true
  [[ -n "${flood_pid:-}" ]] && { kill "$flood_pid" 2>/dev/null; wait "$flood_pid" 2>/dev/null || true; flood_pid=; }
  run_dir=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('run_dir',''))" "$work/rt$i.json" 2>/dev/null || true)
  [[ -z "$run_dir" ]] && run_dir=$(ls -td runs/*/ | head -1)
  grep -h "silences while a standby answered" "$run_dir"/supervisor*.log > "$work/silences$i.txt" || true
  python3 - "$work/rt$i.json" "$work/silences$i.txt" "$i" <<'PY'
import json, re, sys
r = json.load(open(sys.argv[1])) if open(sys.argv[1]).read().strip() else {}
stop = r.get("stop")
outcome = "ok" if r.get("ok") else (f"stop: {stop['text']}" if stop else "not ok")
for line in open(sys.argv[2]):
    which = "start-up" if "first" in line else "after   "
    print(f"run {sys.argv[3]} {which}: {line.split(': ', 2)[-1].strip()}")
print(f"run {sys.argv[3]}: {outcome}")
PY
done | tee "$work/all.txt"
rate=$(python3 bench/graph_rate.py "$graph" "$pkmctl")
python3 - "$work/all.txt" "$rate" <<'PY'
import re, sys
rate = float(sys.argv[2])
tot = {"start-up": {}, "after": {}}
longest = {"start-up": [], "after": []}
for line in open(sys.argv[1]):
    m = re.match(r'run \d+ (start-up|after)\s*: (.*)', line)
    if not m: continue
    kv = dict(x.split('=') for x in m.group(2).split())
    t = tot[m.group(1)]
    for k, v in kv.items():
        if k.startswith('ge') or k == 'episodes': t[k] = t.get(k, 0) + int(v)
    longest[m.group(1)].append(int(kv['longest']))
print(f"in all, {rate:g} Hz (1 cycle = {1e3 / rate:g} ms):")
for which in ("start-up", "after"):
    t, l = tot[which], sorted(longest[which])
    if not l: continue
    ge = "  ".join(f"≥{k[2:]}: {v}" for k, v in t.items() if k.startswith('ge'))
    med = l[len(l) // 2]
    print(f"  {which:8}: {t.get('episodes', 0)} episodes; per run longest median {med} cycles "
          f"({med * 1e3 / rate:.1f} ms), max {l[-1]} ({l[-1] * 1e3 / rate:.1f} ms); {ge}")
PY

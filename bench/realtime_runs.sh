#!/usr/bin/env bash
# Consecutive realtime runs of a graph (a benchmark, not a test): issue 11's acceptance on this
# host. Prints, measured in the same run:
#  1. the lockstep run of the graph (its RMSE_T is the reference; lockstep = the in-process run);
#  2. RUNS (default 5) consecutive `pkmctl launch GRAPH --mode realtime` runs: each one's outcome
#     (ok, or the stop: node, cycle, why), RMSE_T and its ratio to the lockstep run, missed
#     commands (share of cycles), clock slips;
#  3. the host's own floor before and after them: a bare SCHED_FIFO loop at the graph's rate
#     (periodic_loop_bench, 10 s): the share of wake-ups later than a period, which no node of
#     the cell can beat.
# Usage: bench/realtime_runs.sh [GRAPH.pbtxt]   (default deploy/graphs/exp6_delta_cell.pbtxt)
# Environment: RUNS=5, BUILD_DIR=build, BOUND=2 (RMSE_T ratio a run must stay under).
# Exit status 0 when every realtime run finished without a stop within BOUND× the lockstep
# RMSE_T. The machine is shared and noisy: read the figures next to the floor of the same run.
set -euo pipefail
cd "$(dirname "$0")/.."
graph=$(realpath "${1:-deploy/graphs/exp6_delta_cell.pbtxt}")
runs=${RUNS:-5}
bound=${BOUND:-2}
bin=$(realpath "${BUILD_DIR:-build}")
pkmctl=$bin/apps/pkmctl/pkmctl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rate=$(python3 bench/graph_rate.py "$graph" "$pkmctl")

floor() {
  "$bin/bench/periodic_loop_bench" --rate "$rate" --seconds 10 2>&1 || echo "periodic_loop_bench failed"
}

summary() {  # one launch's JSON → one line; prints "ok" or "stop" last for the tally
  python3 - "$1" "$2" "$3" <<'PY'
import json, sys
path, label, reference = sys.argv[1], sys.argv[2], float(sys.argv[3] or "nan")
try:
    r = json.load(open(path))
except Exception as e:
    print(f"{label}: no summary ({e})  stop"); sys.exit()
p = r.get("plant") or {}
rmse = p.get("rmse_translation_mm", float("nan"))
samples = p.get("samples", 0) or 1
missed = p.get("missed_commands", 0)
stop = r.get("stop")
why = "ok" if r.get("ok") and not stop else (
    f"stop at {stop['node']} cycle {stop['cycle']}: {stop['text']}" if stop else "not ok")
ratio = rmse / reference if reference == reference and reference > 0 else float("nan")
print(f"{label}: RMSE_T {rmse:.4f} mm ({ratio:.2f}x lockstep), missed commands {missed} "
      f"({100.0 * missed / samples:.2f} %), clock slips {p.get('clock_slips', 0)} "
      f"({p.get('slipped_ms', 0):.1f} ms)  {why}")
PY
}

echo "graph: $graph ($rate Hz)"
echo "host floor before: $(floor)"
"$pkmctl" launch "$graph" --mode lockstep --json --no-report > "$work/lockstep.json" 2> "$work/lockstep.log" || true
reference=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['plant']['rmse_translation_mm'])" \
  "$work/lockstep.json" 2>/dev/null || echo "")
summary "$work/lockstep.json" "lockstep" "$reference"
good=0
for i in $(seq 1 "$runs"); do
  "$pkmctl" launch "$graph" --mode realtime --json --no-report > "$work/rt$i.json" 2> "$work/rt$i.log" || true
  line=$(summary "$work/rt$i.json" "realtime $i" "$reference")
  echo "$line"
  if [[ "$line" == *"  ok" ]] && python3 -c "
import json,sys; r=json.load(open(sys.argv[1])); sys.exit(0 if r['plant']['rmse_translation_mm'] <= float(sys.argv[2])*float(sys.argv[3]) else 1)" \
      "$work/rt$i.json" "$bound" "$reference"; then
    good=$((good + 1))
  fi
done
echo "host floor after: $(floor)"
echo "$good of $runs realtime runs without a stop within ${bound}x the lockstep RMSE_T"
[[ $good -eq $runs ]]

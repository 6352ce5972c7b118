#!/usr/bin/env bash
# What recording compressed costs the loop (issue 31; a benchmark, not a test): realtime runs of
# a graph (default exp8, VELOCE at 10 kHz, every node in one process with the logger) with its
# recording zstd-compressed (as shipped) and uncompressed (logger.compression COMPRESSION_NONE),
# interleaved ROUNDS times in one run so both see the same machine. Prints per run: missed
# commands, clock slips, the recording's size and bytes per recorded cycle; then the medians.
# Usage: bench/recording_cost.sh [GRAPH.pbtxt]   Environment: ROUNDS=3, BUILD_DIR=build
set -euo pipefail
cd "$(dirname "$0")/.."
graph=$(realpath "${1:-deploy/graphs/exp8_veloce_cell.pbtxt}")
rounds=${ROUNDS:-3}
pkmctl=$(realpath "${BUILD_DIR:-build}")/apps/pkmctl/pkmctl
work=$(mktemp -d)
# The variant beside the original: its relative scenario path must still resolve.
none=$(dirname "$graph")/.recording_cost_none_$$.pbtxt
trap 'rm -rf "$work" "$none"' EXIT
{ cat "$graph"; echo 'logger { compression: COMPRESSION_NONE }'; } > "$none"

for round in $(seq 1 "$rounds"); do
  for variant in zstd none; do
    g=$graph; [ "$variant" = none ] && g=$none
    (cd "$work" && "$pkmctl" launch "$g" --mode realtime --json --no-report > "$work/out.json" || true)
    python3 - "$work/out.json" "$variant" "$round" "$work" <<'PY' | tee -a "$work/lines"
import json, os, sys
r = json.load(open(sys.argv[1]))
p = r.get("plant") or {}
mcap = os.path.join(sys.argv[4], r["run_dir"], "run.mcap")
size = os.path.getsize(mcap) if os.path.exists(mcap) else 0
cycles = p.get("samples", 0) or 1
print(f"{sys.argv[2]} round {sys.argv[3]}: ok {r['ok']}, missed {p.get('missed_commands')} of "
      f"{p.get('samples')}, clock slips {p.get('clock_slips')}, recording {size / 1e6:.1f} MB, "
      f"{size / cycles:.0f} B per cycle")
PY
  done
done
python3 - "$work/lines" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"(\w+) round \d+: .*missed (\d+) of .* recording ([\d.]+) MB, (\d+) B", line)
    if m:
        rows.setdefault(m[1], []).append((int(m[2]), float(m[3]), int(m[4])))
for v, r in rows.items():
    print(f"median {v}: missed {statistics.median(x[0] for x in r)}, "
          f"{statistics.median(x[1] for x in r):.1f} MB, {statistics.median(x[2] for x in r)} B per cycle")
if "zstd" in rows and "none" in rows:
    z = statistics.median(x[2] for x in rows["zstd"]); n = statistics.median(x[2] for x in rows["none"])
    print(f"size ratio none/zstd: {n / z:.2f}")
PY

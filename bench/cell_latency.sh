#!/usr/bin/env bash
# Whole-graph latency and throughput (a benchmark, not a test). Prints medians and tails:
#  1. end-to-end latency plant → controller → supervisor → plant (state k published to command k
#     received) in a realtime run at the robot's rate (default Delta, 1 kHz, exp5 ≈ 20 s) over
#     every cycle (a command that missed the plant's budget counts as +∞, printed "miss"), with
#     the context switches and CPU time of the whole cell per cycle (perf stat, start-up included);
#  2. a plain DDS ping-pong round trip measured in the same run with Cyclone's ddsperf on the
#     same loopback-only setup, as the baseline;
#  3. lockstep cycles per second of the same scenario (the plant's loop, start-up excluded);
#  4. the host's own floor, in the same run: a bare SCHED_FIFO 1 kHz loop (periodic_loop_bench,
#     10 s) — how often and how long this machine stalls a periodic thread with nothing else
#     running (a VM's descheduled vCPUs: tens of ms). The cell cannot miss fewer deadlines.
# Usage: bench/cell_latency.sh [SCENARIO.pbtxt | GRAPH.pbtxt]
# Environment:
#   BUILD_DIR=build        the build tree to measure (relative to the repository or absolute)
#   COMPARE_BUILD_DIR=dir  a second build tree, measured interleaved with the first (A/B)
#   CONFIGS='TAG|BUILD|ENV…[|INPUT]' one configuration per line instead (e.g. the same build with
#                          and without PKM_RT=80), all measured interleaved; INPUT: that
#                          configuration's scenario or graph instead of the argument's
#                          (bench/security_cost.sh: a graph with and without DDS Security)
#   ROUNDS=1               rounds of (realtime, ddsperf, lockstep) per build, interleaved
#   PKM_RT=80[:CPU], PKM_RT_NODES=...   real-time scheduling of the nodes (realtime.h)
# The machine is shared and noisy: compare builds or settings within one run (A/B), and read
# medians and ratios, not single numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
input=${1:-scenarios/files/exp5_delta_rise_vs_adaptive_rise.pbtxt}
input=$(realpath "$input")
rounds=${ROUNDS:-1}
# Configurations: tag, build tree, environment of the launch.
tags=() dirs=() envs=() inputs=()
if [[ -n "${CONFIGS:-}" ]]; then
  while IFS='|' read -r t d e i; do
    [[ -z "$t" ]] && continue
    tags+=("$t"); dirs+=("$(realpath "$d")"); envs+=("$e"); inputs+=("$(realpath "${i:-$input}")")
  done <<< "$CONFIGS"
else
  dirs+=("$(realpath "${BUILD_DIR:-build}")"); tags+=("$(basename "${dirs[0]}")"); envs+=("")
  inputs+=("$input")
  if [[ -n "${COMPARE_BUILD_DIR:-}" ]]; then
    dirs+=("$(realpath "$COMPARE_BUILD_DIR")"); tags+=("$(basename "${dirs[1]}")"); envs+=("")
    inputs+=("$input")
  fi
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
have_perf=0
perf stat -e task-clock true > /dev/null 2>&1 && have_perf=1

stats() {  # reads one number per line (µs); prints median p99 p99.9 max count
  sort -n | awk '{v[NR]=$1} END {if (NR==0) {print "0 0 0 0 0"; exit}
    printf "%.1f %.1f %.1f %.1f %d\n", v[int(NR*0.5)+1], v[int(NR*0.99)], v[int(NR*0.999)], v[NR], NR}'
}
median() {  # of one value per line; "miss" sorts as +∞
  sed 's/^miss$/1e9/' | sort -g | awk '{v[NR]=$1} END {if (NR==0) print "nan"; else print v[int((NR+1)/2)]}' |
    sed 's/^1e+\{0,1\}0*9$/miss/'
}

cat > "$work/cyclone.xml" <<'XML'
<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
<AllowMulticast>false</AllowMulticast></General><Discovery><Peers><Peer Address="127.0.0.1"/></Peers>
<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>
XML

# launch BUILD ENV MODE DOMAIN OUTDIR INPUT: runs the cell, leaves launch.json, perf.txt, run dir
# in OUTDIR
launch() {
  local build=$1 envs=$2 mode=$3 domain=$4 out=$5 what=$6 launch_what
  if grep -q '^ *scenario_file:' "$what"; then launch_what=("$what"); else launch_what=(--scenario "$what"); fi
  mkdir -p "$out"
  local pkmctl="$build/apps/pkmctl/pkmctl" pre=()
  ((have_perf)) && pre=(perf stat -x, -e task-clock,context-switches -o "$out/perf.txt" --)
  # shellcheck disable=SC2086
  # A graph with DDS Security runs on its own domain: its documents are for that domain.
  local on_domain=(--domain "$domain")
  grep -q 'security:' "$what" && on_domain=()
  (cd "$out" && env $envs "${pre[@]}" "$pkmctl" launch "${launch_what[@]}" --mode "$mode" --no-report \
     "${on_domain[@]}" --json > launch.json 2> launch.err) || true
  sed -n 's/.*"run_dir": "\([^"]*\)".*/\1/p' "$out/launch.json"
}
# per_cycle OUTDIR SAMPLES: "CS CPU_US" of the whole cell per cycle (from perf stat)
per_cycle() {
  [[ -s "$1/perf.txt" ]] || { echo "- -"; return; }
  awk -F, -v n="$2" '$3=="task-clock" || $4=="task-clock" {cpu=$1} $3=="context-switches" || $4=="context-switches" {cs=$1}
    END {if (n>0) printf "%.1f %.0f\n", cs/n, cpu*1000/n; else print "- -"}' "$1/perf.txt"
}

declare -A e2e_med e2e_p99 missed cs_rt cpu_rt lock_rate
pp_med=()
domain=91
for ((r = 1; r <= rounds; ++r)); do
  for i in "${!tags[@]}"; do
    tag=${tags[$i]} b=${dirs[$i]} e=${envs[$i]}
    domain=$((domain + 1))
    out="$work/rt-$tag-$r"
    run_dir=$(launch "$b" "$e" realtime $domain "$out" "${inputs[$i]}")
    csv="$out/$run_dir/applied_efforts.csv"
    # Every cycle counts: one whose command missed the budget (latency -1) as +∞ (printed "miss").
    read -r med p99 p999 max n < <(awk -F, '$1 ~ /^[0-9]+$/ {print ($3 > 0 ? $3 / 1000 : 1e9)}' "$csv" 2>/dev/null | stats | sed 's/1000000000.0/miss/g')
    miss=$(grep -o '"missed_commands": [0-9]*' "$out/launch.json" | grep -o '[0-9]*$' || echo "?")
    samples=$(grep -o '"samples": [0-9]*' "$out/launch.json" | grep -o '[0-9]*$' || echo 0)
    read -r cs cpu < <(per_cycle "$out" "$samples")
    if [[ "$n" == 0 ]]; then
      echo "round $r  $tag  realtime: FAILED (no latency record; see below)"
      sed 's/^/    /' "$out/launch.err" | tail -5
      med=nan p99=nan miss=nan cs=nan cpu=nan
    fi
    echo "round $r  $tag  realtime end to end: median $med µs, p99 $p99 µs, p99.9 $p999 µs, max $max µs ($n samples), missed $miss; cell: $cs context switches, $cpu µs CPU per cycle"
    e2e_med[$tag]+="$med "; e2e_p99[$tag]+="$p99 "; missed[$tag]+="$miss "; cs_rt[$tag]+="$cs "; cpu_rt[$tag]+="$cpu "

    # Baseline: Cyclone ddsperf ping-pong, loopback only, 1 kHz, 10 s.
    domain=$((domain + 1))
    CYCLONEDDS_URI="file://$work/cyclone.xml" ddsperf -i $domain -D 12 pong > /dev/null 2>&1 &
    pong=$!
    sleep 1
    CYCLONEDDS_URI="file://$work/cyclone.xml" ddsperf -i $domain -D 10 ping 1kHz > "$work/ping.txt" 2>&1 || true
    kill $pong 2>/dev/null || true
    wait $pong 2>/dev/null || true
    # Per-second lines "... 50% Xus 90% Xus 99% Xus ..."; the median of the per-second medians.
    pp=$(grep -E "^\[[0-9]+\].*mean" "$work/ping.txt" | tail -n +2 | sed -n 's/.* 50% \([0-9.]*\)us.*/\1/p' | median)
    pp99=$(grep -E "^\[[0-9]+\].*mean" "$work/ping.txt" | tail -n +2 | sed -n 's/.* 99% \([0-9.]*\)us.*/\1/p' | median)
    echo "round $r  ddsperf ping-pong 1 kHz: median $pp µs, p99 $pp99 µs (median of per-second values)"
    pp_med+=("$pp")

    floor=$("$b/bench/periodic_loop_bench" --seconds 10 2>&1 || echo "periodic_loop_bench failed")
    echo "round $r  host floor: $floor"

    domain=$((domain + 1))
    out="$work/lock-$tag-$r"
    run_dir=$(launch "$b" "$e" lockstep $domain "$out" "${inputs[$i]}")
    # The plant's log, whatever the graph names the node (plant_server.log for a scenario).
    log=$(grep -l "samples in lockstep" "$out/$run_dir"/*.log 2>/dev/null | head -1 || true)
    samples=$(grep -o '"samples": [0-9]*' "$out/launch.json" | grep -o '[0-9]*$' || echo 0)
    # The plant's loop: from "running … in lockstep" to its "done, … missed commands" (less its
    # 5 × 20 ms end notice); in a composed process's log the other components' "done" come later.
    rate=$(awk -v n="$samples" '
      function t(s) { split(substr(s, 2, 12), a, ":"); return a[1]*3600 + a[2]*60 + a[3] }
      /running .* lockstep/ {t0 = t($1)} /: done, .* missed commands/ {t1 = t($1)}
      END {if (t0 && t1 > t0 + 0.1) printf "%.0f", n / (t1 - t0 - 0.1); else print "nan"}' "$log" 2>/dev/null || echo nan)
    read -r cs cpu < <(per_cycle "$out" "$samples")
    echo "round $r  $tag  lockstep: $samples cycles, $rate cycles/s (plant loop); cell: $cs context switches, $cpu µs CPU per cycle"
    lock_rate[$tag]+="$rate "
  done
done

pp=$(printf '%s\n' "${pp_med[@]}" | median)
echo "== summary (median over $rounds round(s)); targets: e2e median ≤ 2 × ping-pong median, p99 ≤ 250 µs, lockstep ≥ 10 000 cycles/s"
echo "  ddsperf ping-pong median $pp µs"
for tag in "${tags[@]}"; do
  m=$(tr ' ' '\n' <<< "${e2e_med[$tag]}" | grep -v '^$' | median)
  p=$(tr ' ' '\n' <<< "${e2e_p99[$tag]}" | grep -v '^$' | median)
  mi=$(tr ' ' '\n' <<< "${missed[$tag]}" | grep -v '^$' | median)
  c=$(tr ' ' '\n' <<< "${cs_rt[$tag]}" | grep -v '^$' | median)
  u=$(tr ' ' '\n' <<< "${cpu_rt[$tag]}" | grep -v '^$' | median)
  l=$(tr ' ' '\n' <<< "${lock_rate[$tag]}" | grep -v '^$' | median)
  awk -v tag="$tag" -v m="$m" -v p="$p" -v mi="$mi" -v pp="$pp" -v l="$l" -v c="$c" -v u="$u" 'BEGIN {
    if (m == "nan" || m == "") { printf "  %-16s FAILED\n", tag; exit }
    ratio = (pp > 0 && m != "miss") ? m / pp : 1e9
    printf "  %-16s e2e median %6s µs (%.1f × ping-pong: %s), p99 %6s µs (%s), missed %s, lockstep %s cycles/s (%s); cell %s cs, %s µs CPU per realtime cycle\n",
      tag, m, ratio, (ratio <= 2 ? "PASS" : "MISS"), p, (p != "miss" && p <= 250 ? "PASS" : "MISS"), mi, l,
      (l != "nan" && l + 0 >= 10000 ? "PASS" : "MISS"), c, u }'
done

#!/usr/bin/env bash
# Whole-graph latency and throughput (a benchmark, not a test). Prints medians and tails:
#  1. end-to-end latency plant → controller → supervisor → plant (state k published to command k
#     received) in a realtime run at the robot's rate (default Delta, 1 kHz, exp5 ≈ 20 s);
#  2. a plain DDS ping-pong round trip measured in the same run with Cyclone's ddsperf on the
#     same loopback-only setup, as the baseline;
#  3. lockstep cycles per second of the same scenario.
# Usage: bench/cell_latency.sh [SCENARIO]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-scenarios/files/exp5_delta_rise_vs_adaptive_rise.pbtxt}
pkmctl=${BUILD_DIR:-build}/apps/pkmctl/pkmctl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

stats() {  # reads one number per line (µs); prints median p99 p99.9 max
  sort -n | awk '{v[NR]=$1} END {if (NR==0) {print "no samples"; exit}
    printf "median %.1f µs, p99 %.1f µs, p99.9 %.1f µs, max %.1f µs (%d samples)\n",
      v[int(NR*0.5)+1], v[int(NR*0.99)], v[int(NR*0.999)], v[NR], NR}'
}

echo "== end to end (realtime, $scenario)"
(cd "$work" && "$OLDPWD/$pkmctl" launch "$OLDPWD/$scenario" --mode realtime --domain 91 --json > launch.json 2>/dev/null) || true
run_dir=$(sed -n 's/.*"run_dir": "\([^"]*\)".*/\1/p' "$work/launch.json")
e2e=$(awk -F, '$3 > 0 {print $3 / 1000}' "$work/$run_dir/applied_efforts.csv" | stats)
echo "  $e2e"
grep -o '"missed_commands": [0-9]*' "$work/launch.json" | sed 's/^/  /'

echo "== ddsperf ping-pong (Cyclone, loopback only, 1 kHz, 10 s)"
cat > "$work/cyclone.xml" <<'XML'
<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
<AllowMulticast>false</AllowMulticast></General><Discovery><Peers><Peer Address="127.0.0.1"/></Peers>
<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>
XML
export CYCLONEDDS_URI="file://$work/cyclone.xml"
ddsperf -i 92 -D 12 pong > /dev/null 2>&1 &
pong=$!
sleep 1
ddsperf -i 92 -D 10 ping 1kHz > "$work/ping.txt" 2>&1 || true
kill $pong 2>/dev/null || true
# ddsperf prints per-second lines with "mean", "min", "50%", "90%", "99%", "max" round-trip times.
grep -E "^\[[0-9]+\].*mean" "$work/ping.txt" | tail -3 | sed 's/^/  /'
unset CYCLONEDDS_URI

echo "== lockstep throughput"
start=$(date +%s.%N)
(cd "$work" && "$OLDPWD/$pkmctl" launch "$OLDPWD/$scenario" --domain 93 --json > lock.json 2>/dev/null) || true
end=$(date +%s.%N)
samples=$(grep -o '"samples": [0-9]*' "$work/lock.json" | grep -o '[0-9]*')
awk -v s="$samples" -v a="$start" -v b="$end" 'BEGIN {printf "  %d cycles in %.2f s: %.0f cycles/s (incl. start-up)\n", s, b-a, s/(b-a)}'

#!/usr/bin/env bash
# What DDS Security costs the loop (a benchmark, not a test): the same graph plain, secure
# (`pkmctl security init`: authentication, access control, every submessage signed, the data of
# every topic but the loop's four encrypted; deploy/dds/README.md) and secure with the loop's data
# encrypted too (`--encrypt-loop`), measured interleaved in one run by bench/cell_latency.sh —
# realtime end to end latency (state k published → command k received at the plant) and lockstep
# cycles per second — then the ratios to plain of the medians.
# Usage: bench/security_cost.sh [GRAPH.pbtxt]   (default: the main job's graph)
# Environment: BUILD_DIR=build, ROUNDS=1 (rounds of both, interleaved), BACKEND=fastdds|cyclone
#   (the graph's own otherwise), COMPARE_BUILD_DIR=dir: another build tree (before a change),
#   measured interleaved with the same graphs, its tags suffixed "-before".
set -euo pipefail
cd "$(dirname "$0")/.."
graph=$(realpath "${1:-deploy/graphs/exp6_delta_cell.pbtxt}")
build=$(realpath "${BUILD_DIR:-build}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Both copies in one directory: the scenario named absolutely, a fresh domain, and the backend.
scenario=$(sed -n 's/^scenario_file: *"\(.*\)"/\1/p' "$graph")
[[ "$scenario" = /* ]] || scenario=$(realpath "$(dirname "$graph")/$scenario")
domain=$((150 + $$ % 50))
copy() {  # copy OUT DDS_EXTRA
  sed -e "s|^scenario_file: .*|scenario_file: \"$scenario\"|" \
      -e "s|^dds {\(.*\)domain: *[0-9]*|dds {\1domain: $domain|" \
      -e "s|^dds {|dds { $2|" "$graph" > "$1"
  if [[ -n "${BACKEND:-}" ]]; then
    local b=${BACKEND^^}
    sed -i -e 's/ backend: [A-Z]*//' -e "s|^dds {|dds { backend: $b |" "$1"
  fi
}
copy "$work/plain.pbtxt" ""
copy "$work/secure.pbtxt" 'security: "pki" '
copy "$work/encrypted.pbtxt" 'security: "pki_encrypted" '
"$build/apps/pkmctl/pkmctl" security init "$work/secure.pbtxt" --out "$work/pki" > /dev/null
"$build/apps/pkmctl/pkmctl" security init "$work/encrypted.pbtxt" --out "$work/pki_encrypted" \
  --encrypt-loop > /dev/null
echo "graph $graph on domain $domain: plain and with DDS Security ($(grep -o 'backend: [A-Z]*' "$work/plain.pbtxt" | head -1 || echo 'backend: default'))"
configs="plain|$build||$work/plain.pbtxt
secure|$build||$work/secure.pbtxt
encrypted|$build||$work/encrypted.pbtxt"
suffixes=("")
if [[ -n "${COMPARE_BUILD_DIR:-}" ]]; then
  before=$(realpath "$COMPARE_BUILD_DIR")
  configs+="
plain-before|$before||$work/plain.pbtxt
secure-before|$before||$work/secure.pbtxt
encrypted-before|$before||$work/encrypted.pbtxt"
  suffixes+=("-before")
fi
out=$(CONFIGS="$configs" ROUNDS=${ROUNDS:-1} bench/cell_latency.sh | tee /dev/stderr)
# The summary lines: "  TAG  e2e median M µs (...), ..., lockstep L cycles/s (...)"
figure() {  # figure TAG e2e|lockstep
  grep -E "^  $1 " <<< "$out" | sed -n "$([[ $2 == e2e ]] && echo 's/.*e2e median *\([0-9.a-z]*\) µs.*/\1/p' || echo 's/.*lockstep \([0-9.a-z]*\) cycles.*/\1/p')"
}
for suffix in "${suffixes[@]}"; do
  pm=$(figure "plain$suffix" e2e) pl=$(figure "plain$suffix" lockstep)
  echo "== DDS Security cost${suffix:+ (${BUILD_DIR:-build}: this build; -before: ${COMPARE_BUILD_DIR:-})} (to plain$suffix: medians of this run; plain$suffix: realtime end to end $pm µs, lockstep $pl cycles/s)"
  for tag in "secure$suffix" "encrypted$suffix"; do
    awk -v tag="$tag" -v pm="$pm" -v sm="$(figure $tag e2e)" -v pl="$pl" -v sl="$(figure $tag lockstep)" 'BEGIN {
      printf "  %-16s realtime end to end %s µs = %s× plain, lockstep %s cycles/s = %s× plain\n", tag,
        sm, (pm + 0 > 0 && sm + 0 > 0) ? sprintf("%.2f", sm / pm) : "nan",
        sl, (pl + 0 > 0 && sl + 0 > 0) ? sprintf("%.2f", sl / pl) : "nan" }'
  done
done

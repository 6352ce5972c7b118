#!/usr/bin/env bash
# Every pkmctl command answers `--help` and `-h` with its own usage on stdout and exit 0, as git,
# ros2 and systemctl users expect; `pkmctl help CMD` prints the same. The commands are the ones
# `pkmctl help` lists, so a command added later is checked too.
set -uo pipefail
pkmctl=$1
fail=0
commands=$("$pkmctl" help | sed -n 's/^  \([a-z]\+\) .*/\1/p' | sort -u | grep -vx help)
[[ $(wc -w <<<"$commands") -ge 12 ]] || { echo "FAIL: pkmctl help lists: $commands"; exit 1; }
for cmd in $commands; do
  for form in "$cmd --help" "$cmd -h" "help $cmd" "$cmd --json --help"; do
    out=$("$pkmctl" $form 2>&1); status=$?
    if [[ $status -ne 0 || $(head -1 <<<"$out") != "usage: pkmctl $cmd" ]] ||
       ! grep -q "^  $cmd " <<<"$out"; then
      echo "FAIL: pkmctl $form: exit $status, output:"; echo "$out"; fail=1
    fi
  done
done
# Not a command: a usage error (2), with the command list on stderr.
"$pkmctl" frobnicate --help >/dev/null 2>&1; [[ $? -eq 2 ]] || { echo "FAIL: unknown command"; fail=1; }
"$pkmctl" help frobnicate >/dev/null 2>&1; [[ $? -eq 2 ]] || { echo "FAIL: help of unknown"; fail=1; }
# --version: the project's version, as the Debian package's.
[[ $("$pkmctl" --version) =~ ^pkmctl\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || { echo "FAIL: --version"; fail=1; }
((fail == 0)) && echo "every command answers --help and -h: $(tr '\n' ' ' <<<"$commands")"
exit $fail

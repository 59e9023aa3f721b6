#!/bin/bash
# Second tier of a two-tier mutation run (README.md, "Mutation testing"):
# runs every mutant the first tier (tests/mutants/tier1.toml, unit tests
# only) missed, in place in WORKTREE, with .cargo/mutants.toml (the unit,
# integration and command-line tests), niced, into OUT. It seeds OUT with
# every other mutant of `cargo mutants --list` as previously_caught.txt, so
# that `--iterate` runs exactly the first tier's survivors, and keeps their
# list as OUT/tier1-survivors.txt: tests/mutants/tested.py then knows the
# seed for what it is (not a list of tested mutants) and leaves it out.
# usage: tests/mutants/tier2.sh WORKTREE OUT TIER1_OUTPUT_FOLDER...
set -uo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 WORKTREE OUT TIER1_OUTPUT_FOLDER... (folders holding mutants.out/missed.txt)" >&2
  exit 2
fi
wt=$1; out=$2; shift 2
cd "$wt" || exit 1
mkdir -p "$out/mutants.out"
missed=$(mktemp)
for d in "$@"; do
  if [ ! -f "$d/mutants.out/missed.txt" ]; then
    echo "$0: $d/mutants.out/missed.txt: no such file (a first-tier output folder holds one)" >&2
    exit 2
  fi
  cat "$d/mutants.out/missed.txt"
done | sort -u > "$missed"
echo "$(wc -l < "$missed") first-tier survivors"
cargo mutants --list | sort -u | comm -23 - "$missed" > "$out/mutants.out/previously_caught.txt"
mv "$missed" "$out/tier1-survivors.txt"
nice -n 19 cargo mutants --in-place --timeout 240 --iterate --output "$out" > "$out.log" 2>&1
tail -1 "$out.log"
git -C "$wt" checkout -- crates/slushsim/tests/proptest-regressions crates/slushsim/proptest-regressions 2>/dev/null

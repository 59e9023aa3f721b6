#!/bin/bash
# Runs shards K/N of the mutants not yet tested, one after another, in place
# in WORKTREE (a git worktree nothing else builds in), niced; each shard's
# output folder OUT-sK is seeded with TESTED (tests/mutants/tested.py) as
# previously_caught.txt, which `--iterate` drops before it shards. Every
# shard of one seed is a disjoint round-robin sample of the untested rest;
# a stopped shard is best started again in a fresh folder with the same seed
# (a second `--iterate` over its own folder would shard a shorter list).
# With MUTANTS_CONFIG=tests/mutants/tier1.toml (a path inside the worktree)
# the shards run the first tier (unit tests only); their survivors then go
# to tests/mutants/tier2.sh.
# MUTANTS_TIMEOUT (s, default 240) bounds each mutant's tests; the first
# tier's unit tests take 0.3 s unmutated, so 15 s there is ample.
# usage: [MUTANTS_CONFIG=FILE] [MUTANTS_TIMEOUT=S] tests/mutants/chain.sh WORKTREE TESTED N OUT K...
set -uo pipefail
if [ $# -lt 5 ] || [ ! -f "$2" ]; then
  echo "usage: $0 WORKTREE TESTED N OUT K... (TESTED: a file from tests/mutants/tested.py)" >&2
  exit 2
fi
wt=$1; tested=$2; n=$3; prefix=$4; shift 4
cd "$wt" || exit 1
first=1
for k in "$@"; do
  out=$prefix-s$k
  mkdir -p "$out/mutants.out"
  cp "$tested" "$out/mutants.out/previously_caught.txt"
  extra=()
  if [ -n "${MUTANTS_CONFIG:-}" ]; then extra=(--config "$MUTANTS_CONFIG"); fi
  if [ $first = 0 ]; then extra+=(--baseline skip); fi
  nice -n 19 cargo mutants --in-place --timeout "${MUTANTS_TIMEOUT:-240}" "${extra[@]}" --iterate \
    --shard "$k/$n" --sharding round-robin --output "$out" > "$out.log" 2>&1
  rc=$?
  tail -1 "$out.log"
  if [ $rc = 4 ]; then
    # cargo-mutants' exit code for a baseline that fails: no later shard
    # may skip its baseline
    echo "$0: shard $k: the unmutated tree failed (see $out/mutants.out/log/baseline.log); stopped" >&2
    exit 1
  fi
  if grep -qs "undefined hidden symbol" "$out"/mutants.out/log/*.log; then
    # the incremental-cache trap: tests/mutants/tested.py leaves such
    # unviable mutants out of the seed; a fresh cache for the next shard
    echo "$0: shard $k: incremental-cache trap; deleting $wt/target/*/incremental" >&2
    rm -rf "$wt"/target/*/incremental
  fi
  # a mutant that fails a property test appends its case: revert it
  git -C "$wt" checkout -- crates/slushsim/tests/proptest-regressions crates/slushsim/proptest-regressions 2>/dev/null
  first=0
done

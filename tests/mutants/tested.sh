#!/bin/bash
# Prints the names of every mutant the cargo-mutants runs in the given output
# folders tested (caught, missed, timeout, unviable, and the seeds of
# `--iterate` runs), sorted and once each: the seed of a sample of the
# untested rest (README.md, "Mutation testing", seventh sample).
# usage: tests/mutants/tested.sh /tmp/mut-*/mutants.out* > tested.txt
set -euo pipefail
for d in "$@"; do
  for f in caught missed timeout unviable previously_caught; do
    if [ -f "$d/$f.txt" ]; then cat "$d/$f.txt"; fi
  done
done | sort -u

#!/usr/bin/env python3
"""A mutation sample and the same mutants in a later commit
(docs/testing.md, "Mutation score").

`--sample N LIST`: every N-th mutant of a `cargo mutants --list` output, from
the first (what `--shard 0/N --sharding round-robin` runs).

`LIST SAMPLE LATER`: the sample's mutants (drawn from LIST) in the list of a
later commit LATER, matched by file and mutation ignoring line and column
(tests added at the bottom of a file or a seam move the lines), the k-th of
equal mutations of a file in LIST to the k-th in LATER. Prints the matched
names as LATER spells them; names those without a match on stderr.

usage: tests/mutants/same_sample.py --sample N LIST > SAMPLE
       tests/mutants/same_sample.py LIST SAMPLE LATER > SAMPLE_IN_LATER
"""
import re
import sys
from collections import defaultdict

NAME = re.compile(r"^(?P<file>[^:]+):\d+:\d+: (?P<what>.*)$")


def lines(path):
    return [l.rstrip("\n") for l in open(path) if l.strip()]


def keyed(names):
    """name -> (file, mutation, k), k counting equal (file, mutation) in order."""
    seen = defaultdict(int)
    out = {}
    for n in names:
        m = NAME.match(n)
        if not m:
            raise SystemExit(f"not a mutant name: {n!r}")
        k = (m.group("file"), m.group("what"))
        out[n] = (k[0], k[1], seen[k])
        seen[k] += 1
    return out


def main(argv):
    if len(argv) == 4 and argv[1] == "--sample":
        every = int(argv[2])
        for i, n in enumerate(lines(argv[3])):
            if i % every == 0:
                print(n)
        return 0
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    first, sample, later = keyed(lines(argv[1])), lines(argv[2]), lines(argv[3])
    by_key = {k: n for n, k in keyed(later).items()}
    missing = 0
    for n in sample:
        k = first[n]
        if k in by_key:
            print(by_key[k])
        else:
            missing += 1
            print(f"no match: {n}", file=sys.stderr)
    print(f"{len(sample) - missing} of {len(sample)} matched", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env python3
"""Prints the names of every mutant the cargo-mutants runs in the given output
folders tested (caught, missed, timeout, unviable, and the seeds of
`--iterate` runs), sorted and once each: the seed of a sample of the untested
rest (README.md, "Mutation testing").

An unviable mutant whose build log shows the incremental-cache trap (the
linker's "undefined hidden symbol": a stale incremental cache, not the
mutant) is left out, so that a later run tests it again. Such a folder's
worktree needs its `target/<profile>/incremental` deleted. A second-tier
folder (it holds tier1-survivors.txt, tests/mutants/tier2.sh) adds only its
outcomes: its seed is the complement of the mutants it ran.

usage: tests/mutants/tested.py /tmp/mut-*/mutants.out* > tested.txt
"""
import json
import os
import sys

TRAP = "undefined hidden symbol"


def names(folder):
    """The tested names of one `mutants.out` folder."""
    out = set()
    seed = os.path.join(folder, "previously_caught.txt")
    # a second-tier folder (tests/mutants/tier2.sh) is seeded with every
    # mutant but the first tier's survivors: not a list of tested ones
    second_tier = os.path.exists(os.path.join(folder, "..", "tier1-survivors.txt"))
    if os.path.exists(seed) and not second_tier:
        out.update(l for l in open(seed).read().split("\n") if l)
    path = os.path.join(folder, "outcomes.json")
    if os.path.exists(path):
        for o in json.load(open(path))["outcomes"]:
            m = o["scenario"].get("Mutant") if isinstance(o["scenario"], dict) else None
            if m is None:
                continue  # the baseline
            if o["summary"] == "Unviable":
                log = os.path.join(folder, o["log_path"])
                if os.path.exists(log) and TRAP in open(log, errors="replace").read():
                    continue
            out.add(m["name"])
    else:
        # an older run without outcomes: its lists
        for f in ("caught", "missed", "timeout", "unviable"):
            p = os.path.join(folder, f + ".txt")
            if os.path.exists(p):
                out.update(l for l in open(p).read().split("\n") if l)
    return out


def main(argv):
    if not argv:
        print(__doc__.strip().split("\n")[-1], file=sys.stderr)
        return 2
    seen = set()
    for folder in argv:
        if not os.path.isdir(folder):
            print(f"{folder}: not a folder (a cargo-mutants mutants.out folder)", file=sys.stderr)
            return 2
        seen |= names(folder)
    sys.stdout.write("".join(n + "\n" for n in sorted(seen)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

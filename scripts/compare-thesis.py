#!/usr/bin/env python3
"""Compare two `smartjoint thesis` output directories run by run.

Prints every (scenario, controller, interlock) whose RMS error moved by more than
the threshold (default 1 %) with both maximum true wire temperatures and faults,
and how many runs moved. How the figures "N of the 90 runs move by more than 1 %"
in DECISIONS.md and BENCHMARKS.md were counted: build each commit, run
`smartjoint thesis --out DIR` with each, then

    python3 scripts/compare-thesis.py BEFORE_DIR AFTER_DIR [threshold]

Standard library only.
"""
import json
import sys


def runs(directory):
    with open(f"{directory}/summary.json") as f:
        summary = json.load(f)
    return {(r["name"], r["controller"], r.get("interlock")): r for r in summary["scenarios"]}


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    before, after = runs(sys.argv[1]), runs(sys.argv[2])
    threshold = float(sys.argv[3]) if len(sys.argv) == 4 else 0.01
    moved = 0
    for key, a in before.items():
        b = after.get(key)
        if b is None:
            print("only in the first:", key)
            continue
        x, y = a["rms_error_rad"], b["rms_error_rad"]
        if x > 0 and abs(y / x - 1) > threshold:
            moved += 1
            print(f"{key}: {x:.4f} -> {y:.4f} ({100 * (y / x - 1):+.1f} %), "
                  f"max T {a['max_temperature_c']:.1f} -> {b['max_temperature_c']:.1f} °C, "
                  f"faults {a['faults']} -> {b['faults']}")
        elif a["faults"] != b["faults"]:
            print(f"{key}: faults {a['faults']} -> {b['faults']}")
    for key in after.keys() - before.keys():
        print("only in the second:", key)
    print(f"moved by more than {100 * threshold:g} %: {moved} of {len(before)}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Coordinate search over a controller parameter file, scored on the simulated rig.

How far can tuning the shipped parameters alone take a scenario? Starting from
`smartjoint params controller`, each round tries every listed value of each
parameter in turn (the others held) and keeps a change that lowers the score:
the mean RMS (rad) of the true angle over the scenarios, +1 rad per run that
faults. Only the shipped CLI is used, so the search sees what a user sees. Tuned
on the scenarios it scores, its best is a bound for those runs, not a default.

    cargo build --release
    python3 scripts/coordinate-search.py --scenario continuous-interlock \
        --param integral_gain=0.05,0.07,0.1,0.14,0.2 --param dob_weight=0.5,0.7,0.85,1.0

Prints each improvement, then the best file on stdout's last lines. Standard
library only; `--bin` names the smartjoint binary (default target/release).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def render(base, values):
    """`base` (TOML text) with each `key = ...` line set to values[key] (None: "off")."""
    for key, value in values.items():
        text = '"off"' if value is None else value
        base, n = re.subn(r"(?m)^%s = .*$" % re.escape(key), "%s = %s" % (key, text), base)
        if n != 1:
            sys.exit("coordinate-search: `%s = ...` is not a line of the controller file" % key)
    return base


def score(binary, base, values, scenarios, workdir):
    """Mean RMS (rad) over `scenarios`, +1 per faulted run; None if a run fails."""
    path = os.path.join(workdir, "controller.toml")
    with open(path, "w") as f:
        f.write(render(base, values))
    total = 0.0
    for name in scenarios:
        run = subprocess.run(
            [binary, "simulate", name, "--controller-params", path, "--out", workdir],
            capture_output=True, text=True)
        if run.returncode != 0:
            print("  %s rejected: %s" % (values, run.stderr.strip().splitlines()[-1:]), file=sys.stderr)
            return None
        entry = json.loads(run.stdout)
        total += entry["rms_error_rad"] + (1.0 if entry["faults"] else 0.0)
    return total / len(scenarios)


def main():
    cli = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    cli.add_argument("--scenario", action="append", required=True)
    cli.add_argument("--param", action="append", required=True, help="key=v1,v2,... (off: switched off)")
    cli.add_argument("--rounds", type=int, default=2)
    cli.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "smartjoint"))
    args = cli.parse_args()
    grid = {}
    for spec in args.param:
        key, _, values = spec.partition("=")
        grid[key] = [None if v == "off" else v for v in values.split(",") if v]
        if not key or not grid[key]:
            sys.exit("coordinate-search: --param wants key=v1,v2,... (got %r)" % spec)
    base = subprocess.run([args.bin, "params", "controller"], capture_output=True, text=True, check=True).stdout
    for key in grid:
        render(base, {key: None})  # exits on a key the file does not have
    with tempfile.TemporaryDirectory() as workdir:
        best_values = {}
        best = score(args.bin, base, best_values, args.scenario, workdir)
        if best is None:
            sys.exit("coordinate-search: the default file does not run")
        print("default: %.4f rad" % best)
        for _ in range(args.rounds):
            for key, values in grid.items():
                for value in values:
                    trial = dict(best_values, **{key: value})
                    s = score(args.bin, base, trial, args.scenario, workdir)
                    if s is not None and s < best - 1e-5:
                        best, best_values = s, trial
                        print("better: %s = %s gives %.4f rad" % (key, value, best))
    print("best: %.4f rad with %s" % (best, best_values or "the defaults"))
    print(render(base, best_values))


if __name__ == "__main__":
    main()

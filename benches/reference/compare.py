#!/usr/bin/env python3
"""Largest angle difference between two `sample,angle_rad` CSVs (Rust vs Python)."""
import csv
import math
import sys

a = [float(r["angle_rad"]) for r in csv.DictReader(open(sys.argv[1]))]
b = [float(r["angle_rad"]) for r in csv.DictReader(open(sys.argv[2]))]
assert len(a) == len(b), (len(a), len(b))
worst = max(abs(x - y) for x, y in zip(a, b))
first = next((i for i, (x, y) in enumerate(zip(a, b)) if abs(x - y) > 1e-3), None)
print(f"{len(a)} samples, max |Δθ| = {worst:.3e} rad ({math.degrees(worst):.4f}°); first sample off by > 1e-3 rad: {first}")

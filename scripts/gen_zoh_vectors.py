#!/usr/bin/env python3
"""Generate the ZOH discretization vectors that smartjoint-core's tests compare against.

Reference: scipy.signal.cont2discrete(..., method='zoh'). Output is committed at
smartjoint-core/tests/data/zoh_vectors.json, so tests never need scipy.

    python3 -m pip install numpy scipy
    python3 scripts/gen_zoh_vectors.py > smartjoint-core/tests/data/zoh_vectors.json
"""
import json
import sys

import numpy as np
import scipy
from scipy.signal import cont2discrete


def system(rng, n, m, stable):
    """Random (A, B) with eigenvalues of the chosen kind (real parts < 0 or some > 0)."""
    while True:
        a = rng.normal(scale=2.0, size=(n, n))
        eig = np.linalg.eigvals(a).real
        if stable and eig.max() < -0.05:
            break
        if not stable and eig.max() > 0.05:
            break
        if stable:
            # Shift the spectrum left until it is stable.
            a -= (eig.max() + 0.1 + rng.uniform(0, 2)) * np.eye(n)
            break
    b = rng.normal(size=(n, m))
    return a, b


def main():
    rng = np.random.default_rng(20261214)
    cases = []
    taus = [1e-3, 5e-3, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0]
    idx = 0
    for n in range(1, 5):
        for m in range(1, 3):
            for stable in (True, False):
                for rep in range(2):
                    tau = taus[idx % len(taus)]
                    idx += 1
                    a, b = system(rng, n, m, stable)
                    c = np.eye(n)
                    d = np.zeros((n, m))
                    phi, gamma, _, _, _ = cont2discrete((a, b, c, d), tau, method="zoh")
                    cases.append({
                        "n": n, "m": m, "stable": stable, "tau": tau,
                        "a": a.tolist(), "b": b.tolist(),
                        "phi": phi.tolist(), "gamma": gamma.tolist(),
                    })
    json.dump({
        "generator": "scripts/gen_zoh_vectors.py",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "method": "scipy.signal.cont2discrete(..., method='zoh')",
        "cases": cases,
    }, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()

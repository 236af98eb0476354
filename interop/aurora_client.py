"""Real third-party client vs. `smartjoint emulate aurora`: scikit-surgerynditracker
(over the ndicapi C library) connects, tracks and reads frames on a pty.

    python aurora_client.py /dev/pts/N EXPECTED_BEND_DEG MISSING_HANDLE_INDEX
Prints one line per check; exits non-zero on the first failure.
"""
import math
import sys

from sksurgerynditracker.nditracker import NDITracker


def axis(q):
    w, x, y, z = q
    return (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))


def main():
    port, bend_deg, missing_index = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    tracker = NDITracker({"tracker type": "aurora", "serial port": port, "use quaternions": True})
    tracker.start_tracking()
    frames = [tracker.get_frame() for _ in range(3)]
    tracker.stop_tracking()
    tracker.close()
    port_handles, _timestamps, _framenumbers, tracking, quality = frames[-1]
    print(f"handles {list(port_handles)}")
    assert len(port_handles) >= 2, port_handles
    # With quaternions, each row is [q0, qx, qy, qz, x, y, z].
    rows = [list(map(float, t[0])) for t in tracking]
    missing = rows[missing_index]
    assert all(math.isnan(v) for v in missing), f"the MISSING sensor should read NaN, got {missing}"
    print(f"handle index {missing_index} is MISSING -> NaN")
    valid = [r for i, r in enumerate(rows) if i != missing_index]
    if len(valid) >= 2:
        a, b = axis(valid[0][:4]), axis(valid[1][:4])
        dot = sum(x * y for x, y in zip(a, b))
        angle = math.degrees(math.acos(max(-1.0, min(1.0, dot))))
        print(f"relative bend {angle:.3f} deg (expected {bend_deg})")
        assert abs(angle - bend_deg) < 0.05, angle
    print("ok")


if __name__ == "__main__":
    main()

"""The Python package against the command line and against itself.

Run from the repository: `pip install ./python pytest`, then
`pytest python/tests`. The CLI figures come from `cargo run --release -p
smartjoint-cli` (or $SMARTJOINT_BIN)."""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import smartjoint

ROOT = Path(__file__).resolve().parents[2]


def cli(*args):
    binary = os.environ.get("SMARTJOINT_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--release", "--quiet", "-p", "smartjoint-cli", "--"]
    out = subprocess.run(cmd + list(args), cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_simulate_gives_the_clis_figures(tmp_path):
    r = smartjoint.simulate("sine-0.04")
    c = cli("simulate", "sine-0.04", "--out", str(tmp_path))
    assert abs(r.rms_error_rad - c["rms_error_rad"]) <= 1e-12
    assert abs(r.max_temperature_c - c["max_temperature_c"]) <= 1e-12
    assert r.faults == c["faults"] == []
    n = len(r.trace["t_s"])
    assert n == 2000
    for key in ["reference_rad", "angle_rad", "measured_angle_rad", "current_b_a", "current_r_a",
                "temperature_b_c", "temperature_r_c", "estimate_b_c", "power_b_w", "mode"]:
        assert isinstance(r.trace[key], np.ndarray) and r.trace[key].shape == (n,), key
    # The trace is the run: its RMS is the reported one.
    e = r.trace["reference_rad"] - r.trace["angle_rad"]
    assert abs(math.sqrt(np.mean(e * e)) - r.rms_error_rad) < 1e-12


def test_a_pid_and_a_plant_dict_run_as_the_cli_runs_them(tmp_path):
    plant = smartjoint.default_plant_params()
    plant["wire"]["convection_w_m2_c"] = 375.0
    path = tmp_path / "plant.toml"
    # The same plant as a file for the CLI: the TOML `smartjoint params plant` prints, edited.
    text = subprocess.run(
        [os.environ.get("SMARTJOINT_BIN") or "cargo"]
        + ([] if os.environ.get("SMARTJOINT_BIN") else ["run", "--release", "--quiet", "-p", "smartjoint-cli", "--"])
        + ["params", "plant"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout.replace("convection_w_m2_c = 250.0", "convection_w_m2_c = 375.0")
    path.write_text(text)
    r = smartjoint.simulate("sine-0.04", controller="pid-preview", plant_params=plant)
    c = cli("simulate", "sine-0.04", "--controller", "pid-preview", "--plant-params", str(path),
            "--out", str(tmp_path))
    assert abs(r.rms_error_rad - c["rms_error_rad"]) <= 1e-12
    assert r.rms_error_rad != smartjoint.simulate("sine-0.04", controller="pid-preview").rms_error_rad


def test_the_controller_stepped_from_python_reproduces_simulate():
    r = smartjoint.simulate("sine-0.04", preview=False)
    t = r.trace
    ctl = smartjoint.JointController(interlock=False, preview=False)
    assert ctl.window_samples == 1
    n = len(t["t_s"]) - 1  # the last sample's r_{k+1} lies past the trace
    worst = 0.0
    for k in range(n):
        m = t["measured_angle_rad"][k]
        ib, ir, mode = ctl.step(t["reference_rad"][k], None if math.isnan(m) else m, [t["reference_rad"][k + 1]])
        worst = max(worst, abs(ib - t["current_b_a"][k]), abs(ir - t["current_r_a"][k]))
        assert mode == t["mode"][k], k
        ctl.record_power(t["power_b_w"][k], t["power_r_w"][k])
    assert worst == 0.0


def test_errors_are_value_errors_naming_the_field():
    with pytest.raises(ValueError, match="no scenario"):
        smartjoint.simulate("sine-9")
    with pytest.raises(ValueError, match="controller `lqr`"):
        smartjoint.simulate("sine-0.04", controller="lqr")
    plant = smartjoint.default_plant_params()
    plant["wire"]["convection_w_m2_c"] = -1.0
    with pytest.raises(ValueError, match="convection_w_m2_c"):
        smartjoint.simulate("sine-0.04", plant_params=plant)
    params = smartjoint.default_controller_params()
    params["sample_period_s"] = float("nan")
    with pytest.raises(ValueError, match="sample_period_s"):
        smartjoint.JointController(controller_params=params)
    with pytest.raises(ValueError):
        smartjoint.simulate("sine-0.04", plant_params=42)
    with pytest.raises(ValueError, match="preview"):
        smartjoint.simulate("sine-0.04", controller="pid", preview=True)


def test_the_design_model_for_python_control():
    p = smartjoint.linearized_plant()
    assert p.B.shape == (1, 1) and p.B[0, 0] > 0
    assert abs(p.gamma_rad_per_a2 - p.B[0, 0] * p.sample_period_s) < 1e-12
    a, b, c, d, dt = p.discrete()
    assert dt == 0.05 and b[0, 0] == p.gamma_rad_per_a2


def test_robustness_is_the_clis_study(tmp_path):
    s = smartjoint.robustness("sine-0.04", runs=2, spread=0.3, seed=3)
    c = cli("robustness", "--runs", "2", "--spread", "0.3", "--seed", "3", "--threads", "1",
            "--out", str(tmp_path))
    assert s["stats"]["dismc"]["median_rms_rad"] == c["stats"]["dismc"]["median_rms_rad"]
    assert len(s["draws"]) == 4
    assert "sine-0.04" in smartjoint.scenarios()

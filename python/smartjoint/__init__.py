"""smartjoint from Python: the simulated SMA joint, its DISMC controller and
the studies, with numpy arrays.

    >>> import smartjoint
    >>> r = smartjoint.simulate("sine-0.04")
    >>> round(r.rms_error_rad, 4)          # rad, the true angle against the reference
    0.0096
    >>> r.trace["angle_rad"].shape == r.trace["t_s"].shape
    True

Units are in the names: rad, A, °C, W, s. Parameter files are given as a path
to a TOML file or as a dict of the same tables (`default_plant_params()`,
`default_controller_params()`); every error is a ``ValueError`` naming the
field or setting.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _native

__all__ = [
    "SimulationResult",
    "JointController",
    "LinearizedPlant",
    "simulate",
    "robustness",
    "scenarios",
    "linearized_plant",
    "default_plant_params",
    "default_controller_params",
]

Params = Union[None, str, "os.PathLike[str]", Dict[str, Any]]


def _check_finite(d: Any, path: str) -> None:
    """NaN and ±∞ have no JSON or TOML form: refused here, naming the field."""
    if isinstance(d, dict):
        for k, v in d.items():
            _check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(d, (list, tuple)):
        for i, v in enumerate(d):
            _check_finite(v, f"{path}[{i}]")
    elif isinstance(d, float) and not np.isfinite(d):
        raise ValueError(f"`{path}` = {d}: must be finite")


def _params(p: Params) -> Optional[Tuple[str, bool]]:
    """A parameter argument as the native module takes it: (text, is_json)."""
    if p is None:
        return None
    if isinstance(p, dict):
        _check_finite(p, "")
        return (json.dumps(p), True)
    if isinstance(p, (str, os.PathLike)):
        try:
            with open(p, encoding="utf-8") as f:
                return (f.read(), False)
        except OSError as e:
            raise ValueError(f"{os.fspath(p)}: {e.strerror}") from None
    raise ValueError(f"parameters must be a path or a dict, not {type(p).__name__}")


@dataclass
class SimulationResult:
    """One run: its figures and every sample (``trace``: numpy arrays, one
    entry per sample and joint; ``measured_angle_rad`` is NaN where the sensor
    gave nothing; ``mode`` holds the controller's mode names)."""

    scenario: str
    controller: str
    rms_error_rad: float
    rms_error_measured_rad: float
    steady_state_error_rad: Optional[float]
    max_temperature_c: float
    over_t_max_c: Optional[float]
    energy_j: float
    faults: List[str]
    joint_rms_rad: List[float]
    trace: Dict[str, np.ndarray] = field(repr=False)


def simulate(
    scenario: str,
    controller: str = "dismc",
    interlock: Optional[bool] = None,
    plant_params: Params = None,
    controller_params: Params = None,
    controller_model: Params = None,
    seed: int = 1,
    sensor: Optional[str] = None,
    preview: Optional[bool] = None,
) -> SimulationResult:
    """Runs one scenario exactly as ``smartjoint simulate`` does.

    ``controller``: dismc, dismc-no-dob, dismc-thesis, dismc-thesis-no-dob,
    pid or pid-preview. ``interlock``/``preview``: override the scenario's.
    ``plant_params``: the simulated plant; ``controller_model``: the plant file
    whose ``[wire]`` the controller is designed on (default Table 1);
    ``controller_params``: a controller file. ``sensor``: "encoder" or "emt".
    """
    d = _native.simulate(
        scenario,
        controller,
        interlock,
        _params(plant_params),
        _params(controller_params),
        _params(controller_model),
        seed,
        sensor,
        preview,
    )
    trace = {
        k: (np.asarray(v, dtype=object) if k == "mode" else np.asarray(v))
        for k, v in d.pop("trace").items()
    }
    return SimulationResult(trace=trace, **d)


def robustness(
    scenario: str = "sine-0.04",
    runs: int = 100,
    spread: float = 0.2,
    seed: int = 1,
    commission: bool = False,
) -> Dict[str, Any]:
    """A Monte Carlo study as ``smartjoint robustness`` runs it (the same
    draws for the same seed): the study as a dict (``stats`` per controller,
    every draw, the hottest draws)."""
    study = json.loads(_native.robustness_json(scenario, runs, spread, seed, commission))
    study["stats"] = dict(study["stats"])
    return study


def scenarios() -> Dict[str, str]:
    """Every scenario's name and description."""
    return dict(_native.scenarios())


def default_plant_params() -> Dict[str, Any]:
    """The thesis joint's plant file as a dict (edit it and pass it back)."""
    return json.loads(_native.default_plant_json())


def default_controller_params() -> Dict[str, Any]:
    """The default controller parameters for Table 1 as a dict."""
    return json.loads(_native.default_controller_json())


@dataclass(frozen=True)
class LinearizedPlant:
    """The controller's design model (thesis Eq. 15), dθ/dt = B·u with
    u = I² (A²) and θ in rad, as state-space matrices: ``control.ss(p.A, p.B,
    p.C, p.D)`` for python-control, or ``p.discrete()`` sampled at τ."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    input_gain_rad_s_a2: float
    sample_period_s: float
    gamma_rad_per_a2: float

    def discrete(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """θ⁺ = θ + Γ·u: (A, B, C, D, dt)."""
        return (np.eye(1), np.array([[self.gamma_rad_per_a2]]), self.C, self.D, self.sample_period_s)


def linearized_plant(controller_model: Params = None) -> LinearizedPlant:
    """The design model of Table 1's wire, or of ``controller_model``'s."""
    b, tau, gamma = _native.linearized_plant(_params(controller_model))
    return LinearizedPlant(
        A=np.zeros((1, 1)),
        B=np.array([[b]]),
        C=np.eye(1),
        D=np.zeros((1, 1)),
        input_gain_rad_s_a2=b,
        sample_period_s=tau,
        gamma_rad_per_a2=gamma,
    )


class JointController:
    """The joint controller, stepped once per sample period (τ = 50 ms by
    default): ``step(reference_rad, angle_rad=None, ahead_rad=None) ->
    (current_b_a, current_r_a, mode)``, then ``record_power(power_b_w,
    power_r_w)`` with the supply's readback of the currents just set."""

    def __init__(
        self,
        controller: str = "dismc",
        controller_params: Params = None,
        controller_model: Params = None,
        interlock: bool = False,
        preview: bool = True,
    ) -> None:
        self._inner = _native.JointController(
            controller, _params(controller_params), _params(controller_model), interlock, preview
        )

    @property
    def window_samples(self) -> int:
        """How many reference samples ahead ``step`` reads (1 without the preview)."""
        return self._inner.window_samples

    def step(
        self,
        reference_rad: float,
        angle_rad: Optional[float] = None,
        ahead_rad: Optional[Any] = None,
    ) -> Tuple[float, float, str]:
        """One sample: the currents (A) for SMA_B and SMA_R, and the mode."""
        if angle_rad is not None and not isinstance(angle_rad, (int, float, np.floating)):
            raise ValueError(f"angle_rad must be a number or None, not {type(angle_rad).__name__}")
        ahead = None if ahead_rad is None else [float(x) for x in np.asarray(ahead_rad).ravel()]
        return self._inner.step(float(reference_rad), None if angle_rad is None else float(angle_rad), ahead)

    def record_power(self, power_b_w: Optional[float] = None, power_r_w: Optional[float] = None) -> None:
        """The supply's power readback of the currents just set, W."""
        self._inner.record_power(power_b_w, power_r_w)

    def temperatures_c(self) -> Tuple[float, float]:
        """Both wires' estimated temperatures (SMA_B, SMA_R), °C."""
        return self._inner.temperatures_c()

    def reset(self) -> None:
        """Back to rest."""
        self._inner.reset()

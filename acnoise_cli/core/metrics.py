"""Control smoothness of one episode's action signal: pure functions over (T, action_dim).

The paper's practical claim is that autocorrelated noise keeps a robot from jerking; these
numbers measure it per episode. Eq. 8 predicts, from the noise alone (g held constant),
E‖a_t − a_{t−1}‖² = 2σ²/M per dimension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

DEFAULT_CUTOFF_HZ = 2.0


@dataclass(frozen=True)
class ServoThermal:
    """A first-order thermal model of one servo's motor: C dT/dt = P − (T − T_amb)/R_th, with
    winding heat P = R I², the current I = I_stall · τ/τ_max in proportion to the torque's share
    of the servo's maximum, starting at ambient.

    Defaults are the Bioloid's Dynamixel AX-12A. Its datasheet (ROBOTIS e-Manual, AX-12A
    specifications) gives the stall point, 1.5 N·m at 12 V and 1.5 A, so the winding takes
    R = 12 V / 1.5 A = 8 Ω and heats by V·I = 18 W at stall, and an operating limit of
    70 °C. It gives no thermal resistance or time constant: the two below are assumptions of
    the order of a small (~2 W-class) DC motor's winding-to-ambient values, not the AX-12's
    measured ones. A rise is proportional to R_th, so the ratio of two arms' rises does not
    depend on it; τ_th sets how much of an episode's heat is remembered.
    """

    stall_current_a: float = 1.5
    supply_v: float = 12.0
    thermal_resistance_k_per_w: float = 40.0  # assumed (see doc)
    time_constant_s: float = 100.0  # assumed (see doc)

    @property
    def stall_heat_w(self) -> float:
        return self.supply_v * self.stall_current_a  # R I² with R = V / I_stall


AX12 = ServoThermal()


def temperature_rise(forces: np.ndarray, limit: float | np.ndarray, dt: float,
                     servo: ServoThermal = AX12) -> np.ndarray:
    """Each servo's temperature above ambient [K] after each step, (T, n_actuators).

    forces: (T, n) delivered torques, each held for dt; limit: the torque maxima (n,) or one.
    The step is the model's exact solution for heat held constant over it.
    """
    share = np.asarray(forces, float) / np.asarray(limit, float)
    heat = servo.stall_heat_w * share**2
    decay = np.exp(-dt / servo.time_constant_s)
    gain = servo.thermal_resistance_k_per_w * (1 - decay)
    return lfilter([gain], [1.0, -decay], heat, axis=0)


def servo_temperature(forces: np.ndarray, limit: float | np.ndarray, dt: float,
                      servo: ServoThermal = AX12) -> dict[str, float]:
    """An episode's peak temperature rise (hottest servo, hottest moment) and mean rise
    (over servos and steps), each servo read as an AX-12 at the same share of its maximum."""
    if len(forces) == 0:
        return {"temp_rise_peak": 0.0, "temp_rise_mean": 0.0}
    rise = temperature_rise(forces, limit, dt, servo)
    return {"temp_rise_peak": float(rise.max()), "temp_rise_mean": float(rise.mean())}


def mean_sq_increment(actions: np.ndarray) -> float:
    """Mean over steps of ‖a_t − a_{t−1}‖² (summed over action dimensions); 0 if T < 2."""
    if len(actions) < 2:
        return 0.0
    return float((np.diff(actions, axis=0) ** 2).sum(axis=1).mean())


def mean_sq_jerk(actions: np.ndarray, dt: float) -> float:
    """Mean ‖Δ³a/δ³‖²: the control signal read as a position command (servo set-points)."""
    if len(actions) < 4:
        return 0.0
    return float(((np.diff(actions, n=3, axis=0) / dt**3) ** 2).sum(axis=1).mean())


def high_freq_power_fraction(actions: np.ndarray, dt: float,
                             cutoff_hz: float = DEFAULT_CUTOFF_HZ) -> float:
    """Share of the signal's power (mean removed) at frequencies above cutoff_hz."""
    if len(actions) < 4:
        return 0.0
    centred = actions - actions.mean(axis=0)
    power = (np.abs(np.fft.rfft(centred, axis=0)) ** 2).sum(axis=1)
    freqs = np.fft.rfftfreq(len(actions), d=dt)
    total = power[1:].sum()
    return float(power[freqs > cutoff_hz].sum() / total) if total > 0 else 0.0


def actuator_load(forces: np.ndarray, limit: float) -> dict[str, float]:
    """Mean τ² (a Joule-heating proxy for motor temperature) and the share of steps at ±limit.

    forces: (T, n_actuators) as delivered (after clipping); limit: the actuator's maximum.
    """
    if len(forces) == 0:
        return {"mean_sq_force": 0.0, "frac_at_force_limit": 0.0}
    at_limit = np.abs(forces) >= limit * (1 - 1e-9)
    return {"mean_sq_force": float((forces**2).sum(axis=1).mean()),
            "frac_at_force_limit": float(at_limit.mean())}


def episode_metrics(actions: np.ndarray, dt: float,
                    cutoff_hz: float = DEFAULT_CUTOFF_HZ) -> dict[str, float]:
    """All smoothness figures of one episode's actions (T, action_dim) held for dt each."""
    inc = mean_sq_increment(actions)
    return {"mean_sq_action_increment": inc, "action_increment_rate": inc / dt**2,
            "mean_sq_jerk": mean_sq_jerk(actions, dt),
            "high_freq_power_fraction": high_freq_power_fraction(actions, dt, cutoff_hz)}

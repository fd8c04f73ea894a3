"""Closed-loop tests of the inner-loop autopilot on headless JSBSim, every shipped profile at its speeds.

The paper's 2D cases fly at 100, 150 and 200 m/s at 5490 m (REFERENCE.md section 2), the speeds
the f16 and A4 are tested at; the mq9 (a MALE UAV, trim envelope 60-120 m/s at 3000-7000 m) is tested
at 70, 100 and 115 m/s there. The commands the paper needs are 0.3-1.2 m/s^2 horizontal and in 3D
about 0.02 horizontal and 0.007 m/s^2 vertical (REFERENCE.md section 5), so the loops are tested
at 0.1 and 1 m/s^2 horizontal and 0.01 and 0.2 m/s^2 vertical.

The command is re-issued at 20 Hz normal to the current velocity, as the guidance does;
the achieved acceleration is the finite difference of the state velocity at 20 Hz,
projected on the same normals (``normal_accel_enu`` of the guidance types).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.core.units import G0
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.profile import load_profile
from pncag_fdm.guidance.types import normal_accel_enu

ALT_M = 5490.0
#: test speeds per profile, m/s (each inside its profile's trim envelope at ALT_M)
SPEEDS = {"f16": (100.0, 150.0, 200.0), "A4": (100.0, 150.0, 200.0), "mq9": (70.0, 100.0, 115.0)}
CASES = [pytest.param(name, speed, id=f"{name}-{speed:g}") for name, speeds in SPEEDS.items() for speed in speeds]
GUIDANCE_STEPS = 6  # 120 Hz / 6 = 20 Hz guidance updates


@pytest.fixture(scope="module")
def fleet():
    """``fleet(name, bank_loop=False)``: one aircraft per profile and variant, built once per module.

    The bank-loop variant has the outer integral of the horizontal-acceleration error off
    (``ah_ki = 0``), so the command maps to the bank command phi = atan(a_h / g) exactly.
    """
    made = {}

    def get(name, *, bank_loop=False):
        if (name, bank_loop) not in made:
            profile = load_profile(name)
            if bank_loop:
                profile = dataclasses.replace(profile, gains=dataclasses.replace(profile.gains, ah_ki=0.0))
            made[name, bank_loop] = JSBSimAircraft(profile, frame=LocalFrame(37.0, 127.0))
        return made[name, bank_loop]

    return get


def _reset(ac, speed):
    return ac.reset(position_m=(0.0, 0.0, ALT_M), speed_mps=speed, psi_rad=math.pi / 2, gamma_rad=0.0)


def _normals(v):
    """Unit horizontal (left) and vertical normals of the velocity v."""
    return np.array(normal_accel_enu(tuple(v), 1.0, 0.0)), np.array(normal_accel_enu(tuple(v), 0.0, 1.0))


def fly_normal_command(ac, a_h, a_v, duration_s):
    """Fly the normal-acceleration command (a_h left, a_v up) re-issued at 20 Hz.

    Returns arrays (t, achieved a_h, achieved a_v, phi) sampled at 20 Hz.
    """
    dt = GUIDANCE_STEPS * ac.dt_s
    s = ac.state()
    out = []
    for _ in range(int(round(duration_s / dt))):
        v0 = np.array(s.velocity_mps)
        ac.set_command(accel_enu_mps2=normal_accel_enu(tuple(v0), a_h, a_v))
        ac.run(GUIDANCE_STEPS)
        s = ac.state()
        v1 = np.array(s.velocity_mps)
        acc = (v1 - v0) / dt
        nh, nv = _normals(0.5 * (v0 + v1))
        out.append((ac.time_s, acc @ nh, acc @ nv, ac.telemetry()["phi_rad"]))
    return np.array(out).T


@pytest.mark.parametrize(("name", "speed"), CASES)
def test_bank_step_30deg(fleet, name, speed):
    """30 deg bank step: 10-90 % rise < 2 s, overshoot < 15 %, within the 5 % band after 4 s."""
    aircraft = fleet(name, bank_loop=True)
    _reset(aircraft, speed)
    target = math.radians(30.0)
    a_h = -G0 * math.tan(target)  # right turn: a_h is positive left, bank positive right
    t, _, _, phi = fly_normal_command(aircraft, a_h, 0.0, 8.0)
    t = t - t[0] + GUIDANCE_STEPS * aircraft.dt_s
    t10 = t[np.argmax(phi >= 0.1 * target)]
    t90 = t[np.argmax(phi >= 0.9 * target)]
    overshoot = (phi.max() - target) / target
    settled = np.abs(phi[t >= 4.0] - target) <= 0.05 * target
    print(f"{aircraft.profile.name} {speed:.0f} m/s: rise {t90 - t10:.2f} s, overshoot {100 * overshoot:.1f} %")
    assert phi.max() >= 0.9 * target
    assert t90 - t10 < 2.0
    assert overshoot < 0.15
    assert settled.all()


@pytest.mark.parametrize(("name", "speed"), CASES)
@pytest.mark.parametrize(
    ("a_h", "a_v"),
    [(0.1, 0.0), (1.0, 0.0), (0.0, 0.01), (0.0, 0.2)],
    ids=["h0.1", "h1", "v0.01", "v0.2"],
)
def test_acceleration_tracking(fleet, name, speed, a_h, a_v):
    """RMS tracking error after the transient (5 s) at most max(10 %, 0.02 m/s^2).

    0.02 m/s^2 is the floor the task sets; for the 0.01 m/s^2 vertical command it is what
    finite-differenced 20 Hz velocities of a trimmed JSBSim airframe resolve.
    """
    aircraft = fleet(name)
    _reset(aircraft, speed)
    t, ah, av, _ = fly_normal_command(aircraft, a_h, a_v, 20.0)
    after = t >= 5.0
    tol = max(0.1 * max(abs(a_h), abs(a_v)), 0.02)
    rms_h = float(np.sqrt(np.mean((ah[after] - a_h) ** 2)))
    rms_v = float(np.sqrt(np.mean((av[after] - a_v) ** 2)))
    print(f"{aircraft.profile.name} {speed:.0f} m/s cmd ({a_h}, {a_v}): rms h {rms_h:.4f} v {rms_v:.4f}")
    assert rms_h <= tol
    assert rms_v <= tol

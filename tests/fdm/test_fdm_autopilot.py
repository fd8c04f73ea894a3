"""The autopilot system file: the same floats as its one-component-per-signal reference, and its rate.

``aircraft/pncag_autopilot.xml`` computes each loop with the intermediates that no PID, flag or record
needs inlined in the function that uses them, the same operations in the same order, so that at every
frame it flies the floats of the layout it replaced, kept as ``tests/fdm/data/reference_autopilot/`` (one
component per signal). The check flies both on a command sequence that drives every limit the
anti-windup logic guards (bank, roll rate, load factor, the flight-path reference, elevator, aileron,
throttle) and compares every property the adapter reads, every surface command and every anti-windup
flag at each guidance update, by equality.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.core.errors import ProfileError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.fdm.aircraft import _READ, JSBSimAircraft
from pncag_fdm.fdm.model import autopilot_components, autopilot_execrate, autopilot_xml
from pncag_fdm.fdm.profile import find_aircraft_file, load_profile

REFERENCE = Path(__file__).parent / "data" / "reference_autopilot"
FLAGS = tuple(f"pncag/sat/{x}" for x in ("bank", "roll-rate", "load-factor", "throttle", "aileron", "elevator"))
AW = tuple(f"pncag/aw/{x}" for x in ("h", "gamma-ref", "aileron", "elevator", "rudder"))
PROPS = tuple(
    sorted(
        set(_READ)
        | set(FLAGS)
        | set(AW)
        | {
            "fcs/aileron-cmd-norm",
            "fcs/elevator-cmd-norm",
            "fcs/rudder-cmd-norm",
            "fcs/throttle-cmd-norm[0]",
            "position/lat-geod-rad",
            "position/long-gc-rad",
        }
    )
)


def _command(k: int) -> tuple[tuple[float, float, float], float]:
    """The ENU command and the elevator disturbance at guidance update k (20 Hz)."""
    t = k / 20.0
    if t < 10.0:
        return (3.0 * math.sin(0.5 * t), 0.0, 0.5 * math.sin(0.3 * t)), 0.0
    if t < 20.0:
        return (-40.0, 5.0, 30.0), 0.0  # bank, load factor and flight-path bound
    if t < 30.0:
        return (20.0, -8.0, -30.0), 0.05  # the other way, with an elevator disturbance
    return (-15.0, 0.0, 0.0), -0.02  # at surface limits made small at t = 30 s


def _fly(ac: JSBSimAircraft, speed: float, seconds: float) -> tuple[np.ndarray, set[str]]:
    ac.reset(position_m=(0.0, 0.0, 5490.0), speed_mps=speed, psi_rad=math.pi / 2, gamma_rad=0.0)
    get = ac._fdm.get_property_value
    out, flagged = [], set()
    for k in range(int(seconds * 20)):
        cmd, dist = _command(k)
        ac.set_command(accel_enu_mps2=cmd)
        ac._set("pncag/dist/elevator", dist)
        if k == 600:
            ac._set("pncag/lim/aileron", 0.01)
            ac._set("pncag/lim/elevator-inc", 0.01)
        ac.run(6)
        row = [get(p) for p in PROPS]
        flagged |= {p for p, v in zip(PROPS, row, strict=True) if p in FLAGS and v}
        out.append(row)
    return np.array(out), flagged


@pytest.mark.parametrize(
    ("name", "speed", "along"), [("f16", 150.0, "autothrottle"), ("mq9", 100.0, "drop"), ("A4", 150.0, "autothrottle")]
)
def test_the_autopilot_flies_the_floats_of_its_one_component_per_signal_reference(monkeypatch, name, speed, along):
    profile = dataclasses.replace(load_profile(name), autopilot_rate_hz=None)  # every frame, as the reference
    frame = LocalFrame(37.0, 127.0)
    shipped = JSBSimAircraft(profile, frame=frame, along_track=along)
    monkeypatch.setenv("PNCAG_AIRCRAFT_PATH", str(REFERENCE))
    reference = JSBSimAircraft(profile, frame=frame, along_track=along)
    monkeypatch.delenv("PNCAG_AIRCRAFT_PATH")
    assert len(autopilot_components(REFERENCE / "pncag_autopilot.xml")) > len(
        autopilot_components(find_aircraft_file("pncag_autopilot.xml"))
    )
    a, flagged = _fly(shipped, speed, 38.0)
    b, _ = _fly(reference, speed, 38.0)
    assert flagged == set(FLAGS)  # every limit was reached
    assert np.array_equal(a, b, equal_nan=True)


def test_the_loops_run_at_the_profiles_rate_the_sensors_at_every_frame(tmp_path):
    xml = autopilot_xml(find_aircraft_file("pncag_autopilot.xml"), 3, 2).decode()
    assert xml.count('execrate="3"') == 1 and '<channel name="pncag loops" execute="pncag/engaged" execrate="3">' in xml
    assert "fcs/throttle-cmd-norm[0]" in xml and "fcs/throttle-cmd-norm[1]" in xml
    assert "execrate" not in autopilot_xml(find_aircraft_file("pncag_autopilot.xml"), 1, 1).decode()
    assert autopilot_execrate(None, 1 / 120) == 1
    assert autopilot_execrate(60.0, 1 / 120) == 2
    assert autopilot_execrate(50.0, 1 / 120) == 2  # the nearest whole number of frames
    assert autopilot_execrate(500.0, 1 / 120) == 1
    bad = tmp_path / "pncag_autopilot.xml"
    bad.write_text('<system name="x"><channel name="c" execute="pncag/engaged"></channel></system>')
    with pytest.raises(ProfileError, match=r"pncag_autopilot\.xml: no component named 'pncag/speed/throttle'"):
        autopilot_xml(bad, 1, 1)


def test_the_shipped_profiles_state_their_autopilot_rate():
    for name in ("f16", "A4", "mq9"):
        ac = JSBSimAircraft(load_profile(name), frame=LocalFrame(37.0, 127.0))
        assert ac.autopilot_execrate == 2 and ac.autopilot_rate_hz == pytest.approx(60.0)

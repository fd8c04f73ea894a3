"""JSBSim adapter: one airframe on one ``FGFDMExec`` with the pncag inner-loop autopilot.

This module (with the rest of :mod:`pncag_fdm.fdm`) is the only place that imports
jsbsim. Units: SI and radians in the interface; feet, knots and degrees appear only in
JSBSim property names here.

Design
------
The inner loops (bank, vertical path, sideslip, airspeed) run inside JSBSim's own step as
the ``<system>`` ``aircraft/pncag_autopilot.xml`` (C++; every frame, or at the profile's
``[autopilot] rate_hz``). Python writes the
acceleration command (a held ENU vector) when the guidance updates and reads one envelope
flag per step. That keeps the per-step Python cost to a ``run()`` call and one property
read, which is what makes the closed loop nearly as fast as bare JSBSim; it also keeps
the loops testable through properties (every loop signal a PID integrates, a limit flags or
Python records is a ``pncag/...`` property).

The model is loaded by :func:`pncag_fdm.fdm.model.load_model` (the model with the pncag systems
added).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import attrgetter

from pncag_fdm.core.errors import EnvelopeExit, ProfileError, TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.core.state import AircraftState
from pncag_fdm.core.units import FT
from pncag_fdm.fdm.model import AUTOPILOT_SYSTEM, autopilot_components, autopilot_execrate, jsbsim_module, load_model
from pncag_fdm.fdm.profile import AirframeProfile, find_aircraft_file
from pncag_fdm.fdm.trim import STATES as TRIM_STATES
from pncag_fdm.fdm.trim import newton_trim
from pncag_fdm.guidance.types import GuidanceCommand

#: Turbulence model used when ``turbulence_severity > 0``: JSBSim's MIL-F-8785C/MIL-HDBK-1797
#: Tustin form (``atmosphere/turb-type`` 4); severity is its probability-of-exceedance index 1-7.
_TURB_TYPE_TUSTIN = 4
#: 20 ft wind speed that goes with each severity index in MIL-HDBK-1797 (light 15 kt,
#: moderate 30 kt, severe 45 kt), in ft/s, used only as the model's low-altitude input.
_WIND20_FPS = {1: 25.3, 2: 38.0, 3: 50.6, 4: 63.3, 5: 75.9, 6: 75.9, 7: 75.9}

ENVELOPE_REASONS = ("stall", "overspeed", "ground", "non-finite")


class MissingPropertyError(ProfileError):
    """A JSBSim property the adapter reads or writes does not exist in the loaded model."""


# Properties the adapter reads or writes from Python. Checked once after loading.

#: What :meth:`JSBSimAircraft.state` reads, in its order.
_STATE_PROPS = (
    "position/lat-geod-rad",
    "position/long-gc-rad",
    "position/h-sl-ft",
    "velocities/v-north-fps",
    "velocities/v-east-fps",
    "velocities/v-down-fps",
)
#: What :meth:`JSBSimAircraft.sample` returns after the state: each column (units in the names; flags 0/1)
#: with the JSBSim property it is made from. The heading and the achieved acceleration are turned into the
#: local frame (``psi_rad`` from the true heading; ``accel_x/y/z_mps2`` from the NED acceleration, the
#: 0.05 s derivative filter of the inertial velocity), the airspeed into m/s; the rest are as JSBSim has them.
_SAMPLE = (
    ("phi_rad", "attitude/phi-rad"),
    ("theta_rad", "attitude/theta-rad"),
    ("psi_rad", "attitude/psi-rad"),
    ("alpha_rad", "aero/alpha-rad"),
    ("beta_rad", "aero/beta-rad"),
    ("airspeed_mps", "velocities/vtrue-fps"),
    ("load_factor", "accelerations/Nz"),
    ("elevator_rad", "fcs/elevator-pos-rad"),
    ("aileron_rad", "fcs/left-aileron-pos-rad"),
    ("rudder_rad", "fcs/rudder-pos-rad"),
    ("throttle_cmd", "fcs/throttle-cmd-norm[0]"),
    ("bank_cmd_rad", "pncag/roll/bank-cmd-rad"),
    ("load_factor_cmd", "pncag/pitch/n-cmd"),
    ("accel_x_mps2", "pncag/acc/east-mps2"),
    ("accel_y_mps2", "pncag/acc/north-mps2"),
    ("accel_z_mps2", "pncag/acc/down-mps2"),
    ("sat_bank", "pncag/sat/bank"),
    ("sat_roll_rate", "pncag/sat/roll-rate"),
    ("sat_load_factor", "pncag/sat/load-factor"),
    ("sat_throttle", "pncag/sat/throttle"),
    ("sat_aileron", "pncag/sat/aileron"),
    ("sat_elevator", "pncag/sat/elevator"),
    ("sat_rudder", "pncag/sat/rudder"),
)
_SAMPLE_PROPS = tuple(prop for _, prop in _SAMPLE)
#: Every property the adapter reads.
_READ = (
    *_STATE_PROPS,
    *_SAMPLE_PROPS,
    "position/h-agl-ft",
    "velocities/p-aero-rad_sec",
    "velocities/q-aero-rad_sec",
    "velocities/r-aero-rad_sec",
    "flight-path/gamma-rad",
    "fcs/right-aileron-pos-rad",
    "fcs/pitch-trim-cmd-norm",
    "pncag/envelope-flag",
    "pncag/pitch/h-ref-m",
    "pncag/pitch/gamma-ref-rad",
    "pncag/speed/ref-mps",
    "pncag/speed/along-int",
    "pncag/speed/throttle",
    "pncag/a/h-mps2",
    "pncag/a/v-mps2",
    "pncag/a/along-mps2",
)
#: What :meth:`JSBSimAircraft.reset` sets to zero before the initial condition: the autopilot off and every
#: command neutral, so that a reused FDM trims like a fresh one.
_NEUTRAL = (
    "pncag/engaged",
    "pncag/cmd/a-east-mps2",
    "pncag/cmd/a-north-mps2",
    "pncag/cmd/a-up-mps2",
    "pncag/dist/elevator",
    "fcs/aileron-cmd-norm",
    "fcs/elevator-cmd-norm",
    "fcs/rudder-cmd-norm",
    "fcs/pitch-trim-cmd-norm",
    "fcs/roll-trim-cmd-norm",
    "fcs/yaw-trim-cmd-norm",
    "atmosphere/wind-down-fps",
    "atmosphere/turb-type",
    "atmosphere/turbulence/milspec/severity",
)
#: Every property the adapter writes (the neutral ones and the rest).
_WRITE = (
    *_NEUTRAL,
    "ic/vt-fps",
    "ic/psi-true-rad",
    "ic/gamma-rad",
    "ic/phi-rad",
    "ic/beta-rad",
    "ic/vn-fps",
    "ic/ve-fps",
    "ic/vd-fps",
    "ic/lat-geod-rad",
    "ic/long-gc-rad",
    "ic/h-sl-ft",
    "ic/vw-mag-fps",
    "ic/vw-dir-deg",
    "ic/terrain-elevation-ft",
    "gear/gear-cmd-norm",
    "simulation/do_simple_trim",
    "simulation/randomseed",
    "atmosphere/wind-north-fps",
    "atmosphere/wind-east-fps",
    "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
    "pncag/cmd/along-enable",
    "pncag/ref/speed-base-mps",
    "pncag/ref/gamma0-rad",
    "pncag/ref/h0-m",
    "pncag/trim/aileron",
    "pncag/trim/rudder",
    "pncag/trim/throttle",
)
#: The autopilot's limits: each property with the profile value it holds (an attribute path of the profile).
_LIMITS = (
    ("pncag/lim/bank-rad", "limits.bank_max_rad"),
    ("pncag/lim/roll-rate-rad_sec", "limits.roll_rate_max_rad_s"),
    ("pncag/lim/n-min", "limits.load_factor_min"),
    ("pncag/lim/n-max", "limits.load_factor_max"),
    ("pncag/lim/elevator-inc", "limits.elevator_increment_max"),
    ("pncag/lim/aileron", "limits.aileron_max"),
    ("pncag/lim/rudder-inc", "limits.rudder_increment_max"),
    ("pncag/lim/throttle-min", "throttle.cmd_min"),
    ("pncag/lim/throttle-max", "throttle.cmd_max"),
    ("pncag/lim/speed-ref-min-mps", "limits.speed_ref_min_mps"),
    ("pncag/lim/speed-ref-max-mps", "limits.speed_ref_max_mps"),
    ("pncag/lim/alpha-max-rad", "limits.alpha_stall_rad"),
    ("pncag/lim/overspeed-mps", "limits.overspeed_mps"),
    ("pncag/lim/ground-m", "limits.ground_margin_m"),
)
_LIMIT_PROPS = tuple(prop for prop, _ in _LIMITS)
_GAIN_PROPS = {
    "k_phi": "pncag/gain/k-phi",
    "ah_ki": "pncag/gain/ah-ki",
    "roll_ff": "pncag/gain/roll-ff",
    "roll_kp": "pncag/gain/roll-kp",
    "roll_ki": "pncag/gain/roll-ki",
    "k_h": "pncag/gain/k-h",
    "k_gamma": "pncag/gain/k-gamma",
    "k_hi": "pncag/gain/k-hi",
    "q_ff": "pncag/gain/q-ff",
    "q_kp": "pncag/gain/q-kp",
    "q_ki": "pncag/gain/q-ki",
    "beta_kp": "pncag/gain/beta-kp",
    "beta_ki": "pncag/gain/beta-ki",
    "v_kp": "pncag/gain/v-kp",
    "v_ki": "pncag/gain/v-ki",
}


def _engine_props(n: int) -> tuple[str, ...]:
    return tuple(f"fcs/throttle-cmd-norm[{i}]" for i in range(n)) + tuple(
        f"fcs/throttle-pos-norm[{i}]" for i in range(n)
    )


class JSBSimAircraft:
    """One airframe flown by JSBSim with the pncag inner-loop autopilot.

    Parameters
    ----------
    profile:
        The airframe profile (:func:`pncag_fdm.fdm.profile.load_profile`).
    frame:
        The scenario's local frame; positions and velocities are given and returned in it.
    dt_s:
        JSBSim step, s (default 1/120). The autopilot's loops run every ``autopilot_execrate``
        frames (from the profile's ``[autopilot] rate_hz``; every frame without it), at
        ``autopilot_rate_hz``.
    along_track:
        ``"drop"``: the along-track component of the command is ignored and the autothrottle
        holds the airspeed set at :meth:`reset` (or by ``speed_cmd_mps``); ``"autothrottle"``:
        it is integrated into the airspeed reference.
    extra_telemetry:
        Further JSBSim property names to report in :meth:`telemetry` (checked at start-up).
    trim_fallback:
        When JSBSim's trim fails, trim with :func:`pncag_fdm.fdm.trim.newton_trim` (default
        True). After :meth:`reset`, ``trim_method`` says which one trimmed (``"jsbsim"`` or
        ``"newton"``) and ``trim_residuals`` holds the Newton trim's residual accelerations
        (udot, wdot, qdot, vdot, pdot, rdot in ft/s^2 and rad/s^2; None after JSBSim's).

    Raises
    ------
    ProfileError
        The model or the autopilot system file cannot be found or loaded.
    MissingPropertyError
        A property the adapter uses (or one of ``extra_telemetry``) does not exist.
    """

    def __init__(
        self,
        profile: AirframeProfile,
        *,
        frame: LocalFrame,
        dt_s: float = 1.0 / 120.0,
        along_track: str = "autothrottle",
        extra_telemetry: Sequence[str] = (),
        trim_fallback: bool = True,
    ):
        if along_track not in ("drop", "autothrottle"):
            raise ValueError(f"along_track must be 'drop' or 'autothrottle', got {along_track!r}")
        if not (math.isfinite(dt_s) and 1e-4 <= dt_s <= 0.05):
            raise ValueError(f"dt_s must be within [1e-4, 0.05] s, got {dt_s!r}")
        self.profile = profile
        self.frame = frame
        self.dt_s = float(dt_s)
        #: frames per run of the autopilot's loops, and the rate they run at (Hz)
        self.autopilot_execrate = autopilot_execrate(profile.autopilot_rate_hz, self.dt_s)
        self.autopilot_rate_hz = 1.0 / (self.autopilot_execrate * self.dt_s)
        self.along_track = along_track
        self.trim_fallback = bool(trim_fallback)
        self.trim_method: str | None = None
        self.trim_residuals: tuple[float, ...] | None = None
        self._steps = 0
        self._trimmed = False
        self._cmd_enu = (0.0, 0.0, 0.0)
        self._jac = None
        self._extra = tuple(extra_telemetry)
        self._build()

    def _build(self) -> None:
        """Load the model on a new FDM and find its properties (at start-up, and after a Newton trim)."""
        self._fdm = load_model(self.profile, self.dt_s)
        self._nodes = self._check_properties(self._extra)
        self._run = self._fdm.run
        self._flag = self._nodes["pncag/envelope-flag"]
        g = self._nodes
        # bound getters of the per-update reads (state and sample), in their order
        self._state_getters = tuple(g[name].get_double_value for name in _STATE_PROPS)
        self._sample_getters = tuple(g[name].get_double_value for name in _SAMPLE_PROPS)
        self._cmd_setters = tuple(g[f"pncag/cmd/a-{axis}-mps2"].set_double_value for axis in ("east", "north", "up"))
        self._ever_reset = False
        self._ic_touched = False
        self._set_gains()
        pm = self._fdm.get_property_manager()
        # the loops' signals, zeroed at every engagement: a fresh FDM's values, so that a reused one
        # starts its loops as a fresh one does (the loops read their anti-windup flags and the reference
        # of the frame before; at a rate below the frame rate, what they held until their first run)
        self._loop_nodes = tuple(
            pm.get_node(name, False) for name in autopilot_components(find_aircraft_file(f"{AUTOPILOT_SYSTEM}.xml"))
        )

    # ------------------------------------------------------------------ construction
    def _check_properties(self, extra: tuple[str, ...]) -> dict:
        pm = self._fdm.get_property_manager()
        engines = _engine_props(self.profile.throttle.engines)
        names = _READ + _WRITE + _LIMIT_PROPS + tuple(_GAIN_PROPS.values()) + engines + extra
        nodes = {}
        missing = []
        for name in names:
            node = pm.get_node(name, False) if pm.hasNode(name) else None
            if node is None:
                missing.append(name)
            else:
                nodes[name] = node
        if missing:
            raise MissingPropertyError(
                f"JSBSim model {self.profile.jsbsim_model!r} ({self.profile.source_file}) has no propert"
                f"{'y' if len(missing) == 1 else 'ies'} {', '.join(repr(m) for m in missing)}"
            )
        return nodes

    def _set(self, name: str, value: float) -> None:
        self._nodes[name].set_double_value(float(value))

    def _get(self, name: str) -> float:
        return self._nodes[name].get_double_value()

    def _set_gains(self) -> None:
        """The profile's gains and limits into the autopilot's properties (:data:`_GAIN_PROPS`, :data:`_LIMITS`)."""
        p = self.profile
        for field, prop in _GAIN_PROPS.items():
            self._set(prop, getattr(p.gains, field))
        for prop, path in _LIMITS:
            self._set(prop, attrgetter(path)(p))

    # ------------------------------------------------------------------ public API
    @property
    def time_s(self) -> float:
        """Simulated time since the last :meth:`reset`, s."""
        return self._steps * self.dt_s

    def reset(
        self,
        *,
        position_m: Sequence[float],
        speed_mps: float,
        psi_rad: float,
        gamma_rad: float,
        wind_enu_mps: Sequence[float] = (0.0, 0.0, 0.0),
        turbulence_severity: int = 0,
        turbulence_seed: int = 0,
    ) -> AircraftState:
        """Initialise, start the engines, raise the gear, trim, and engage the autopilot.

        Parameters
        ----------
        position_m:
            Local ENU position, m (z is geodetic height, set as JSBSim's ``ic/h-sl-ft``, which
            differs from the WGS84 ellipsoidal height by up to 3 cm).
        speed_mps:
            True airspeed, m/s.
        psi_rad:
            Heading in the local frame, rad from x (east) toward y (north).
        gamma_rad:
            Flight-path angle, rad, positive up.
        wind_enu_mps:
            Constant wind (the velocity of the air), local ENU, m/s. The horizontal part is in
            the trim; a vertical part is applied after the trim and the autopilot absorbs it.
        turbulence_severity:
            0 for none, else JSBSim's MIL-HDBK-1797 (Tustin) probability-of-exceedance index 1-7.
        turbulence_seed:
            Seed of JSBSim's own turbulence generator (non-negative int).

        Raises
        ------
        TrimError
            JSBSim cannot trim here, or the trim needs what the profile forbids (afterburner,
            alpha beyond the stall limit). The message names the airframe, speed, altitude
            and the profile's trim envelope.
        """
        x, y, z, speed, psi, gamma, wind, sev, seed = self._validate(
            position_m, speed_mps, psi_rad, gamma_rad, wind_enu_mps, turbulence_severity, turbulence_seed
        )
        self._restart()
        lat, lon, h = self.frame.to_geodetic(x, y, z)
        heading = self.frame.true_heading_from_psi(lat, lon, psi)
        we, wn, wu = self.frame.enu_to_geodetic_enu(lat, lon, wind)
        self._neutral(seed)
        self._initial_condition(lat, lon, h, heading, speed, gamma, we, wn)
        envelope = self.profile.trim_envelope
        where = (
            f"{self.profile.name} ({self.profile.jsbsim_model}) at {speed:.1f} m/s, {h:.0f} m, "
            f"gamma {gamma_rad:+.4f} rad (profile trim envelope {envelope.describe()})"
        )
        self._trim(where)
        throttle = self._check_trim(where)
        self._engage(throttle, wu, sev)
        return self.state()

    # ------------------------------------------------------------------ the steps of a reset
    @staticmethod
    def _validate(position_m, speed_mps, psi_rad, gamma_rad, wind_enu_mps, turbulence_severity, turbulence_seed):
        """:meth:`reset`'s arguments checked and as floats (a ``ValueError`` for a wrong one)."""
        x, y, z = (float(v) for v in position_m)
        speed = float(speed_mps)
        values = (x, y, z, speed, float(psi_rad), float(gamma_rad), *map(float, wind_enu_mps))
        if not all(math.isfinite(v) for v in values) or len(tuple(wind_enu_mps)) != 3:
            raise ValueError("reset needs finite position, speed, angles and a 3-component wind")
        if speed <= 0.0:
            raise ValueError(f"speed_mps must be positive, got {speed!r}")
        sev = int(turbulence_severity)
        if sev != turbulence_severity or not 0 <= sev <= 7:
            raise ValueError(f"turbulence_severity must be an integer in 0..7, got {turbulence_severity!r}")
        if int(turbulence_seed) != turbulence_seed or turbulence_seed < 0:
            raise ValueError(f"turbulence_seed must be a non-negative integer, got {turbulence_seed!r}")
        return x, y, z, speed, float(psi_rad), float(gamma_rad), wind_enu_mps, sev, turbulence_seed

    def _restart(self) -> None:
        """The FDM back to its initial state: a new one after a Newton trim, JSBSim's reset after a flight."""
        if self._ic_touched:
            # the Newton trim moved the initial condition's attitude, which JSBSim's setters
            # cannot put back to the bit: a new FDM, so that this reset trims as a fresh one
            self._build()
        if self._ever_reset:
            # turbulence off before the reset: JSBSim's reset runs one initial-condition pass with the
            # turbulence model cleared, which with turbulence still on makes its velocities NaN, and
            # the NaN stays in the airframe's own control filters (no later trim succeeds)
            for name in ("atmosphere/turb-type", "atmosphere/turbulence/milspec/severity", "pncag/engaged"):
                self._set(name, 0.0)
            self._fdm.reset_to_initial_conditions(0)
            # the reset also restores the system's declared interface values: set the profile again
            self._set_gains()
        self._ever_reset = True
        self._trimmed = False
        self._steps = 0
        self._cmd_enu = (0.0, 0.0, 0.0)
        self._jac = None

    def _neutral(self, turbulence_seed: int) -> None:
        """Autopilot off and every command neutral (:data:`_NEUTRAL`), so that a reused FDM trims like a fresh one."""
        for name in _NEUTRAL:
            self._set(name, 0.0)
        for i in range(self.profile.throttle.engines):
            self._set(f"fcs/throttle-cmd-norm[{i}]", 0.0)  # a fresh FDM's value
        self._set("pncag/cmd/along-enable", 1.0 if self.along_track == "autothrottle" else 0.0)
        self._set("simulation/randomseed", int(turbulence_seed))

    def _initial_condition(self, lat, lon, h, heading, speed, gamma, we, wn) -> None:
        """JSBSim's initial condition: the geodetic position, the wind, the heading and the ground velocity."""
        self._set("ic/lat-geod-rad", lat)
        self._set("ic/long-gc-rad", lon)
        self._set("ic/h-sl-ft", h / FT)
        self._set("ic/terrain-elevation-ft", 0.0)
        # Initial velocity given over the ground: the air velocity (true airspeed, true heading,
        # flight-path angle in the air mass) plus the horizontal wind. JSBSim's initial conditions
        # couple heading, sideslip and wind (setting the true airspeed or sideslip with a wind set
        # turns the heading); the ground velocity with the wind and the heading set first gives
        # zero sideslip, the airspeed asked for and the heading asked for.
        w_h = math.hypot(we, wn)
        self._set("ic/vw-mag-fps", w_h / FT)
        self._set("ic/vw-dir-deg", math.degrees(math.atan2(we, wn)) if w_h > 0.0 else 0.0)
        self._set("ic/psi-true-rad", heading)
        self._set("ic/phi-rad", 0.0)
        cg = math.cos(gamma)
        self._set("ic/vn-fps", (speed * cg * math.cos(heading) + wn) / FT)
        self._set("ic/ve-fps", (speed * cg * math.sin(heading) + we) / FT)
        self._set("ic/vd-fps", -speed * math.sin(gamma) / FT)

    def _trim(self, where: str) -> None:
        """Engines running, gear up, JSBSim's trim; the Newton trim where that fails (``trim_method``)."""
        fdm = self._fdm
        jsbsim = jsbsim_module()
        jsbsim_failed = False
        try:
            fdm.run_ic()
            fdm.get_propulsion().init_running(-1)
            self._set("gear/gear-cmd-norm", 0.0)
            fdm.run_ic()
            # through FGFDMExec.__setitem__: a trim failure thrown from a property node's
            # setter would abort the process instead of raising TrimFailureError
            fdm["simulation/do_simple_trim"] = 1
        except jsbsim.TrimFailureError:
            jsbsim_failed = True
        except jsbsim.BaseError as exc:
            raise TrimError(f"JSBSim failed to initialise {where}: {exc}") from None
        self.trim_method = "jsbsim"
        self.trim_residuals = None
        if jsbsim_failed:
            if not self.trim_fallback:
                raise TrimError(f"JSBSim cannot trim {where}")
            th = self.profile.throttle
            self._ic_touched = True
            result = newton_trim(fdm, engines=th.engines, throttle_range=(th.cmd_min, th.cmd_max))
            if not result.acceptable:
                worst = ", ".join(
                    f"{name.split('/')[-1]} {r:.2g}" for (name, _), r in zip(TRIM_STATES, result.residuals, strict=True)
                )
                raise TrimError(f"JSBSim cannot trim {where}, nor can the Newton trim (residuals {worst})")
            self.trim_method = "newton"
            self.trim_residuals = result.residuals

    def _check_trim(self, where: str) -> float:
        """The trim refused where it needs what the profile forbids (alpha beyond stall, afterburner); its throttle."""
        alpha = self._get("aero/alpha-rad")
        if not math.isfinite(alpha) or alpha > self.profile.limits.alpha_stall_rad:
            raise TrimError(
                f"trim of {where} needs alpha {math.degrees(alpha):.1f} deg, beyond the stall limit "
                f"{math.degrees(self.profile.limits.alpha_stall_rad):.1f} deg"
            )
        throttle = self._get("fcs/throttle-cmd-norm[0]")
        th = self.profile.throttle
        if not th.cmd_min - 1e-9 <= throttle <= th.cmd_max + 1e-9:
            extra = (
                " (afterburner, not allowed by the profile)"
                if th.afterburner_above is not None and (throttle > th.afterburner_above)
                else ""
            )
            raise TrimError(
                f"trim of {where} needs throttle {throttle:.3f}, outside the profile's "
                f"[{th.cmd_min:g}, {th.cmd_max:g}]{extra}"
            )
        return throttle

    def _engage(self, throttle: float, wind_up_mps: float, severity: int) -> None:
        """The trim as the autopilot's references, the vertical wind and the turbulence on, the autopilot engaged."""
        self._set("pncag/trim/aileron", self._get("fcs/aileron-cmd-norm"))
        self._set("pncag/trim/rudder", self._get("fcs/rudder-cmd-norm"))
        self._set("pncag/trim/throttle", throttle)
        self._set("pncag/ref/speed-base-mps", self._get("velocities/vtrue-fps") * FT)
        self._set("pncag/ref/gamma0-rad", self._get("flight-path/gamma-rad"))
        self._set("pncag/ref/h0-m", self._get("position/h-sl-ft") * FT)
        self._set("atmosphere/wind-down-fps", -wind_up_mps / FT)
        if severity > 0:
            self._set("atmosphere/turb-type", _TURB_TYPE_TUSTIN)
            self._set("atmosphere/turbulence/milspec/severity", severity)
            self._set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", _WIND20_FPS[severity])
        for node in self._loop_nodes:
            node.set_double_value(0.0)
        self._set("pncag/engaged", 1.0)
        self._trimmed = True

    # ------------------------------------------------------------------ commands and stepping
    def set_command(
        self,
        command: GuidanceCommand | None = None,
        *,
        accel_enu_mps2: Sequence[float] | None = None,
        speed_cmd_mps: float | None = None,
    ) -> None:
        """Set the acceleration command (local ENU, m/s^2), held until the next call.

        Give either a :class:`GuidanceCommand` (its :meth:`~GuidanceCommand.accel_enu`) or
        ``accel_enu_mps2``; with neither, the command is zero: fly straight, hold altitude
        and airspeed. ``speed_cmd_mps`` (true airspeed, m/s) moves the autothrottle's
        reference to that value (the along-track command then integrates from it).
        """
        if command is not None and accel_enu_mps2 is not None:
            raise ValueError("give either command or accel_enu_mps2, not both")
        if command is not None:
            a = command.accel_enu()
        elif accel_enu_mps2 is not None:
            a = tuple(float(v) for v in accel_enu_mps2)
            if len(a) != 3:
                raise ValueError(f"accel_enu_mps2 needs 3 components, got {len(a)}")
        else:
            a = (0.0, 0.0, 0.0)
        if not all(math.isfinite(v) for v in a):
            raise ValueError(f"acceleration command must be finite, got {a!r}")
        if not self._trimmed:
            raise RuntimeError("call reset() before set_command()")
        self._cmd_enu = a
        if a == (0.0, 0.0, 0.0):
            e, n, u = a
        else:
            # the projection Jacobian of the last state() call (the guidance reads the state
            # just before commanding; it changes by ~1e-7 rad of convergence per metre flown)
            j = self._jac
            if j is None:
                self.state()
                j = self._jac
            j00, j01, j10, j11 = j
            det = j00 * j11 - j01 * j10
            gx, gy, u = a
            e = (j11 * gx - j01 * gy) / det
            n = (-j10 * gx + j00 * gy) / det
        self._set("pncag/cmd/a-east-mps2", e)
        self._set("pncag/cmd/a-north-mps2", n)
        self._set("pncag/cmd/a-up-mps2", u)
        if speed_cmd_mps is not None:
            v = float(speed_cmd_mps)
            if not math.isfinite(v) or v <= 0.0:
                raise ValueError(f"speed_cmd_mps must be positive and finite, got {speed_cmd_mps!r}")
            self._set("pncag/ref/speed-base-mps", v - self._get("pncag/speed/along-int"))

    def write_command(self, accel_enu_mps2: tuple[float, float, float], east: float, north: float, up: float) -> None:
        """Write a command already checked and projected by the caller: ``accel_enu_mps2`` (finite) as
        :meth:`set_command` would project it with :attr:`jacobian`, into the local geodetic ``east``, ``north``,
        ``up`` the autopilot reads. For a loop that computes the projection itself (compiled,
        :mod:`pncag_fdm.studies.compiled.jsbsim_loop`); no check here."""
        self._cmd_enu = accel_enu_mps2
        self._cmd_setters[0](east)
        self._cmd_setters[1](north)
        self._cmd_setters[2](up)

    @property
    def jacobian(self) -> tuple[float, float, float, float]:
        """``(j00, j01, j10, j11)``: the projection's Jacobian at the last :meth:`state` (columns the image of a
        1 m step east and north), what :meth:`set_command` projects a command with."""
        if self._jac is None:
            self.state()
        return self._jac

    def set_wind(self, wind_enu_mps: Sequence[float]) -> None:
        """Change the constant wind (local ENU, m/s) from now on, e.g. for a gust."""
        w = tuple(float(v) for v in wind_enu_mps)
        if len(w) != 3 or not all(math.isfinite(v) for v in w):
            raise ValueError(f"wind needs 3 finite components, got {wind_enu_mps!r}")
        lat = self._get("position/lat-geod-rad")
        lon = self._get("position/long-gc-rad")
        e, n, u = self.frame.enu_to_geodetic_enu(lat, lon, w)
        self._set("atmosphere/wind-north-fps", n / FT)
        self._set("atmosphere/wind-east-fps", e / FT)
        self._set("atmosphere/wind-down-fps", -u / FT)

    def set_elevator_disturbance(self, elevator_norm: float) -> None:
        """Add ``elevator_norm`` to the autopilot's elevator command (an upset input; 0 to end it)."""
        v = float(elevator_norm)
        if not math.isfinite(v) or abs(v) > 1.0:
            raise ValueError(f"elevator disturbance must be within [-1, 1], got {elevator_norm!r}")
        self._set("pncag/dist/elevator", v)

    def step(self) -> None:
        """Advance one ``dt_s`` (JSBSim and the autopilot).

        Raises
        ------
        EnvelopeExit
            With reason ``"stall"`` (alpha beyond the profile's limit), ``"overspeed"``,
            ``"ground"`` (below the profile's ground margin) or ``"non-finite"``.
        """
        self._run()
        self._steps += 1
        if self._flag.get_double_value() != 0.0:
            self._envelope_exit()

    def run(self, n_steps: int) -> None:
        """``n_steps`` calls of :meth:`step` (same result, a little less Python per step)."""
        run = self._run
        flag = self._flag.get_double_value
        for _ in range(n_steps):
            run()
            self._steps += 1
            if flag() != 0.0:
                self._envelope_exit()

    def _envelope_exit(self) -> None:
        flag = self._flag.get_double_value()
        t = self.time_s
        lim = self.profile.limits
        where = f"{self.profile.name} at t = {t:.3f} s"
        if not math.isfinite(flag):
            raise EnvelopeExit("non-finite", f"{where}: the JSBSim state is not finite")
        bits = int(round(flag))
        if bits & 1:
            alpha = self._get("aero/alpha-rad")
            raise EnvelopeExit(
                "stall",
                f"{where}: alpha {math.degrees(alpha):.1f} deg beyond the stall limit "
                f"{math.degrees(lim.alpha_stall_rad):.1f} deg",
            )
        if bits & 2:
            v = self._get("velocities/vtrue-fps") * FT
            raise EnvelopeExit("overspeed", f"{where}: true airspeed {v:.1f} m/s above {lim.overspeed_mps:.1f} m/s")
        h = self._get("position/h-agl-ft") * FT
        raise EnvelopeExit("ground", f"{where}: height above ground {h:.1f} m below {lim.ground_margin_m:.1f} m")

    def state(self) -> AircraftState:
        """Position (local ENU, m) and inertial velocity (local ENU, m/s)."""
        lat, lon, h, vn, ve, vd = [get() for get in self._state_getters]
        pos, ((j00, j01), (j10, j11)) = self.frame.local_and_jacobian(lat, lon, h * FT)
        self._jac = (j00, j01, j10, j11)
        vel = ((j00 * ve + j01 * vn) * FT, (j10 * ve + j11 * vn) * FT, -vd * FT)
        # a NaN or an infinity anywhere makes the sum non-finite (one test instead of six)
        if not math.isfinite(pos[0] + pos[1] + pos[2] + vel[0] + vel[1] + vel[2]):
            raise EnvelopeExit("non-finite", f"{self.profile.name} at t = {self.time_s:.3f} s: state not finite")
        return AircraftState(position_m=pos, velocity_mps=vel)

    #: Names of the values :meth:`sample` returns after the state (units in the names; flags 0/1).
    SAMPLE_COLUMNS = tuple(column for column, _ in _SAMPLE)

    def sample(self) -> tuple[AircraftState, tuple[float, ...]]:
        """The state and the :data:`SAMPLE_COLUMNS` values, from one projection call.

        The cheap per-update record of the simulation loop: like :meth:`state` plus a
        subset of :meth:`telemetry`, with the heading and the achieved acceleration
        (0.05 s derivative filter) turned into the local frame by the same Jacobian.
        """
        st = self.state()
        j00, j01, j10, j11 = self._jac
        (phi, theta, hd, alpha, beta, vt, nz, de, da, dr, thr, bank, ncmd, ae, an, ad, *flags) = [
            get() for get in self._sample_getters
        ]
        se, cn = math.sin(hd), math.cos(hd)
        psi = math.atan2(j10 * se + j11 * cn, j00 * se + j01 * cn)
        values = (
            phi,
            theta,
            psi,
            alpha,
            beta,
            vt * FT,
            nz,
            de,
            da,
            dr,
            thr,
            bank,
            ncmd,
            j00 * ae + j01 * an,
            j10 * ae + j11 * an,
            -ad,
            *flags,
        )
        return st, values

    def telemetry(self) -> dict[str, float]:
        """Attitude, air data, surfaces, throttle, commanded/achieved acceleration, saturation flags.

        Angles in rad, speeds m/s, accelerations m/s^2 (``*_enu`` in the local frame; the
        achieved one is the inertial acceleration through a 0.05 s derivative filter),
        load factor in g (body-axis ``Nz``), flags 0/1. Extra properties keep their names.
        """
        g = self._get
        lat = g("position/lat-geod-rad")
        lon = g("position/long-gc-rad")
        heading = g("attitude/psi-rad")
        psi = self.frame.psi_from_true_heading(lat, lon, heading)
        ach = self.frame.ned_to_enu_velocity(
            lat, lon, (g("pncag/acc/north-mps2"), g("pncag/acc/east-mps2"), g("pncag/acc/down-mps2"))
        )
        out = {
            "time_s": self.time_s,
            "phi_rad": g("attitude/phi-rad"),
            "theta_rad": g("attitude/theta-rad"),
            "psi_rad": psi,
            "alpha_rad": g("aero/alpha-rad"),
            "beta_rad": g("aero/beta-rad"),
            "gamma_rad": g("flight-path/gamma-rad"),
            "airspeed_mps": g("velocities/vtrue-fps") * FT,
            "load_factor": g("accelerations/Nz"),
            "p_rad_s": g("velocities/p-aero-rad_sec"),
            "q_rad_s": g("velocities/q-aero-rad_sec"),
            "r_rad_s": g("velocities/r-aero-rad_sec"),
            "elevator_rad": g("fcs/elevator-pos-rad"),
            "aileron_left_rad": g("fcs/left-aileron-pos-rad"),
            "aileron_right_rad": g("fcs/right-aileron-pos-rad"),
            "rudder_rad": g("fcs/rudder-pos-rad"),
            "throttle_cmd": g("fcs/throttle-cmd-norm[0]"),
            "throttle_pos": g("fcs/throttle-pos-norm[0]"),
            "bank_cmd_rad": g("pncag/roll/bank-cmd-rad"),
            "load_factor_cmd": g("pncag/pitch/n-cmd"),
            "h_ref_m": g("pncag/pitch/h-ref-m"),
            "gamma_ref_rad": g("pncag/pitch/gamma-ref-rad"),
            "speed_ref_mps": g("pncag/speed/ref-mps"),
            "accel_cmd_h_mps2": g("pncag/a/h-mps2"),
            "accel_cmd_v_mps2": g("pncag/a/v-mps2"),
            "accel_cmd_along_mps2": g("pncag/a/along-mps2"),
            "accel_cmd_e_mps2": self._cmd_enu[0],
            "accel_cmd_n_mps2": self._cmd_enu[1],
            "accel_cmd_u_mps2": self._cmd_enu[2],
            "accel_e_mps2": ach[0],
            "accel_n_mps2": ach[1],
            "accel_u_mps2": ach[2],
            "sat_bank": g("pncag/sat/bank"),
            "sat_roll_rate": g("pncag/sat/roll-rate"),
            "sat_load_factor": g("pncag/sat/load-factor"),
            "sat_throttle": g("pncag/sat/throttle"),
            "sat_aileron": g("pncag/sat/aileron"),
            "sat_elevator": g("pncag/sat/elevator"),
            "sat_rudder": g("pncag/sat/rudder"),
        }
        for name in self._extra:
            out[name] = g(name)
        return out

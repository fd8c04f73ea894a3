"""The scenario format: every key, its type, unit, default and meaning.

This table is the single source of truth: the loader validates against it and the
README's table of keys is checked against it by a test. A key's unit is in its name
(``_m``, ``_mps``, ``_deg``, ``_s``, ``_hz``); values are converted to SI and radians
when the scenario is loaded.
"""

from __future__ import annotations

from ..core.keys import REQUIRED, Key
from ..core.limits import MAX_MAGNITUDE
from ..guidance.types import DEFAULT_TIE_TOLERANCE_DEG
from ..guidance.uncertainty import DEFAULT_MAX_ACCEL_MPS2

__all__ = ["KEYS", "MAX_MAGNITUDE", "REQUIRED", "Key"]


KEYS: tuple[Key, ...] = (
    Key("", "name", "str", REQUIRED, "Scenario name (shipped scenarios: the file's stem)."),
    Key("", "source", "str", REQUIRED, "Where the numbers come from: what is from the paper, what is reconstructed."),
    Key("", "description", "str", "", "Free text."),
    Key("", "origin_lat_deg", "float", REQUIRED, "Geodetic latitude of the local frame's origin, deg, within +-89."),
    Key("", "origin_lon_deg", "float", REQUIRED, "Geodetic longitude of the local frame's origin, deg."),
    Key(
        "guidance", "law", "choice", REQUIRED, "PNCAG law: `2d` (Section 2) or `3d` (Section 6).", choices=("2d", "3d")
    ),
    Key(
        "guidance",
        "navigation_constant",
        "float",
        3.0,
        "N of Eqs. (1), (39), (40); stable for N > 2 (Eq. 13).",
        "positive",
    ),
    Key(
        "guidance", "safety_radius_m", "float", REQUIRED, "R_p, radius of the safety circle or cylinder, m.", "positive"
    ),
    Key(
        "guidance",
        "safety_half_height_m",
        "float",
        304.8,
        "R_h, half height of the safety cylinder (3D), m.",
        "positive",
    ),
    Key(
        "guidance",
        "altitude_min_m",
        "float",
        None,
        "Lower operating altitude of the vertical weights, Eq. (63), m; required by the 3D law.",
    ),
    Key(
        "guidance",
        "altitude_max_m",
        "float",
        None,
        "Upper operating altitude of the vertical weights, Eq. (64), m; required by the 3D law.",
    ),
    Key(
        "guidance",
        "rate_hz",
        "float",
        20.0,
        "Guidance update rate, Hz; commands are held in between (zero-order hold). Its period must be a "
        "whole number of `simulation.dt_s` steps.",
        "positive",
    ),
    Key(
        "guidance",
        "navigation_gain",
        "float",
        3.0,
        "PN gain on the goal's line of sight in navigation mode.",
        "positive",
    ),
    Key(
        "guidance",
        "tie_tolerance_deg",
        "float",
        DEFAULT_TIE_TOLERANCE_DEG,
        "Relative bearings within this of zero are a head-on tie, broken to the right, deg.",
        "nonnegative",
    ),
    Key(
        "guidance",
        "lookahead_s",
        "float",
        None,
        "Ignore conflicts whose closest approach is further ahead than this, s (default: no limit).",
        "positive",
    ),
    Key(
        "guidance",
        "preempt_ratio",
        "float",
        0.8,
        "A new conflict pre-empts the current threat when its time to closest approach is below this "
        "fraction of the threat's.",
        "fraction",
    ),
    Key(
        "guidance",
        "avoidance",
        "choice",
        "pncag",
        "Avoidance law: `pncag` (the paper's), `mvp` (the modified voltage potential, the baseline law: see "
        "`[mvp]`) or `none` (unequipped: navigation only, the baseline of a risk ratio); `pncag run --avoidance` "
        "overrides it.",
        choices=("pncag", "mvp", "none"),
    ),
    Key("guidance", "latch_plane", "bool", True, "3D: keep the plane chosen by Eq. (73) for the rest of an avoidance."),
    Key(
        "guidance",
        "vertical_hold_time_s",
        "float",
        2.0,
        "3D: time constant of the vertical hold over or under the cylinder (the terminal phase of a vertical "
        "avoidance, not in the paper), s.",
        "positive",
    ),
    Key(
        "guidance",
        "threat_coast_s",
        "float",
        5.0,
        "A threat whose track goes missing is kept this long, its last estimate carried forward at constant "
        "velocity, before it is released, s.",
        "nonnegative",
    ),
    Key(
        "guidance",
        "blind_time_s",
        "float",
        0.25,
        "3D: the vertical PN is switched off this long before the cylinder's front edge, where its command is "
        "singular (not in the paper), s.",
        "nonnegative",
    ),
    Key("guidance", "goal_radius_m", "float", 100.0, "The goal is reached within this distance, m.", "positive"),
    Key(
        "guidance",
        "max_accel_mps2",
        "float",
        None,
        "Bound on the command's magnitude, m/s^2 (default: none, as in the paper; the law is singular on the "
        "safety boundary).",
        "positive",
    ),
    Key(
        "guidance",
        "region",
        "choice",
        "paper",
        "The region the law protects: `paper` (the safety circle or cylinder of `safety_radius_m` and "
        "`safety_half_height_m`, as in the paper), `do365` (DO-365's well clear, not in the paper: 2D, the cone "
        "of a circle of `(1 + region_margin) HMD*`, its edge reached `TAUMOD + region_time_margin_s` before the "
        "tangent point; 3D, the cylinder of `(1 + region_margin) HMD*` and `(1 + region_margin) ZTHR` swept that "
        "long toward the ownship) or `f3442` (ASTM F3442's well clear, a cylinder with no time test: the paper's "
        "region of `(1 + region_margin)` times its DMOD of 2000 ft and ZTHR of 250 ft).",
        choices=("paper", "do365", "f3442"),
    ),
    Key(
        "guidance",
        "region_margin",
        "float",
        0.1,
        "`do365`: the protected radius's margin over HMD* (and in 3D the half height's over ZTHR); `f3442`: over "
        "F3442's DMOD and ZTHR; a fraction.",
        "nonnegative",
    ),
    Key(
        "guidance",
        "region_time_margin_s",
        "float",
        5.0,
        "`do365`: the horizon's margin over DO-365's modified tau threshold (35 s), s.",
        "nonnegative",
    ),
    Key(
        "guidance",
        "one_sided",
        "bool",
        None,
        '2D: the one-sided command on perfect information (and on tracks with `uncertainty.mode = "off"`): '
        "while the relative velocity points outside the cone on the kept side, no command turns it back toward "
        "the intruder (default: on in the `do365` region, off in the paper's and `f3442`'s; tracks follow "
        "`uncertainty.one_sided`).",
    ),
    Key(
        "mvp",
        "lookahead_s",
        "float",
        60.0,
        "MVP: conflicts whose closest approach is further ahead than this are ignored, s.",
        "positive",
    ),
    Key(
        "mvp",
        "margin",
        "float",
        1.05,
        "MVP: margin factor f (>= 1) of the protected zone (`guidance.safety_radius_m`, "
        "`guidance.safety_half_height_m`) the predicted closest approach is moved out to.",
    ),
    Key(
        "mvp",
        "one_sided",
        "bool",
        False,
        "MVP: no velocity change that pulls a predicted miss already beyond the zone's edge (`margin` times "
        "the zone) back to it, on perfect information (`false`: the change from either side; a tracked "
        'conflict with `uncertainty.mode = "aware"` follows `uncertainty.one_sided`).',
    ),
    Key(
        "mvp",
        "directions",
        "choice",
        "auto",
        "MVP: the resolution directions: `horizontal` (heading, and speed with `mvp.speed`), `vertical` (climb "
        "or descent), `both` (per conflict the smaller change), or `auto` (`horizontal` for the 2D law, `both` "
        "for the 3D law).",
        choices=("auto", "horizontal", "vertical", "both"),
    ),
    Key("mvp", "speed", "bool", True, "MVP: horizontal resolutions change the speed as well as the heading."),
    Key(
        "mvp",
        "time_constant_s",
        "float",
        3.0,
        "MVP: time constant of the heading, speed and flight-path errors of the commanded velocity; also the "
        "shortest time to closest approach a velocity change is sized for, s.",
        "positive",
    ),
    Key(
        "mvp",
        "max_speed_change_fraction",
        "float",
        0.2,
        "MVP: the commanded horizontal speed stays within this fraction of the start speed, in [0, 1).",
        "nonnegative",
    ),
    Key(
        "mvp",
        "resume",
        "choice",
        "direct",
        "MVP: the return after a conflict: `direct` to the goal (navigation mode), or `route`: back onto the "
        "straight line from the start to the goal.",
        choices=("direct", "route"),
    ),
    Key(
        "mvp",
        "route_lookahead_s",
        "float",
        30.0,
        'MVP, `resume = "route"`: the aim point\'s distance ahead on the route, in seconds of flight.',
        "positive",
    ),
    Key(
        "uncertainty",
        "mode",
        "choice",
        "aware",
        "How PNCAG and MVP treat a track (no effect on perfect information): `aware`, the region grown by the "
        "track's error and latched, entry on a mature and persistent conflict, release with hysteresis, a "
        "one-sided and bounded command (`pncag_fdm.guidance.uncertainty`); `off`: a track flown as if it were "
        "the truth, as the paper's law does.",
        choices=("aware", "off"),
    ),
    Key(
        "uncertainty",
        "position_z_score",
        "float",
        1.5,
        "`aware`: z-score of the horizontal position error in the radius's growth (DO-365B `h_pos_z_score`).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "velocity_z_score_min",
        "float",
        0.5,
        "`aware`: z-score of the velocity error at zero range (DO-365B `h_vel_z_score_min`).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "velocity_z_score_max",
        "float",
        1.0,
        "`aware`: z-score of the velocity error at `velocity_z_distance_m` and beyond (DO-365B `h_vel_z_score_max`).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "velocity_z_distance_m",
        "float",
        9260.0,
        "`aware`: the range over which the velocity z-score ramps, m (5 nmi, DO-365B `h_vel_z_distance`).",
        "positive",
    ),
    Key(
        "uncertainty",
        "vertical_position_z_score",
        "float",
        0.75,
        "`aware`, 3D: z-score of the altitude error in the half height's growth (DO-365B `v_pos_z_score`).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "vertical_velocity_z_score",
        "float",
        1.5,
        "`aware`, 3D: z-score of the vertical-rate error (DO-365B `v_vel_z_score`).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "inflation_horizon_s",
        "float",
        30.0,
        "`aware`: the velocity error's lever arm is the time to closest approach capped at this, s.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "max_inflation_m",
        "float",
        1000.0,
        "`aware`: cap on the radius's growth, m (the half height's: a third of it).",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "persistence_s",
        "float",
        2.0,
        "`aware`: a tracked conflict must hold this long before it is taken, s.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "maturity_updates",
        "int",
        5,
        "`aware`: a track must have used this many measurements before its conflict is taken.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "lookahead_s",
        "float",
        60.0,
        "`aware`, PNCAG: a tracked conflict counts only when its time to closest approach (or to the predicted "
        "loss, `lookahead_to`) is within this, s (MVP's look-ahead is `mvp.lookahead_s`).",
        "positive",
    ),
    Key(
        "uncertainty",
        "lookahead_to",
        "choice",
        "cpa",
        "`aware`, PNCAG: what `lookahead_s` counts to: `cpa`, the closest approach, or "
        "`loss`, the predicted loss of the protected region (its modified-tau test with the grown radius as "
        "DMOD and the law's horizon as threshold; 3D: and within the grown half height).",
        choices=("cpa", "loss"),
    ),
    Key(
        "uncertainty",
        "far_lookahead_s",
        "float",
        0.0,
        "`aware`, PNCAG: a tracked conflict beyond `lookahead_s` and within this counts when the estimate alone "
        "(the region not grown by the track's error) is in conflict; at most `lookahead_s` (0): none, s.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "urgent_time_s",
        "float",
        25.0,
        "`aware`: below this time to closest approach the persistence and maturity gates are waived, s.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "release_s",
        "float",
        5.0,
        "`aware`: a tracked threat is released after it has been past this long (DAIDALUS `hysteresis_time`), s.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "side_z_score",
        "float",
        1.5,
        "`aware`, PNCAG 2D: a predicted miss within this many of its standard deviations of zero is a tie, "
        "turned right (14 CFR 91.113(e)); 0: the side of the estimated miss.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "reversal",
        "bool",
        False,
        "`aware`, PNCAG 2D: reverse the latched side when the predicted miss lies on the other side by more than "
        "`reversal_z_score` of its standard deviations (`false`: the side stays latched for the avoidance).",
    ),
    Key(
        "uncertainty",
        "reversal_z_score",
        "float",
        2.0,
        "`aware`, PNCAG 2D, with `reversal`: how many of its standard deviations the miss must lie on the other "
        "side for the side to be reversed.",
        "nonnegative",
    ),
    Key(
        "uncertainty",
        "one_sided",
        "bool",
        True,
        "`aware`: PNCAG (2D) flies no command that turns the relative velocity back toward the intruder from "
        "outside the latched cone (`false`: PN pulls it back to the cone's edge, as the paper's law does); MVP "
        "no change that pulls a miss beyond its grown zone's edge back to it (see `mvp.one_sided`).",
    ),
    Key(
        "uncertainty",
        "max_accel_mps2",
        "float",
        DEFAULT_MAX_ACCEL_MPS2,
        "`aware`: bound on the command while avoiding a tracked threat, m/s^2 (default `g sqrt(3)`, a level "
        "turn at load factor 2, 60 deg of bank; `guidance.max_accel_mps2` still applies).",
        "positive",
    ),
    Key("ownship", "position_m", "vec3", REQUIRED, "Start (east, north, altitude), m."),
    Key("ownship", "speed_mps", "float", REQUIRED, "Start speed (true airspeed in still air), m/s.", "positive"),
    Key("ownship", "heading_deg", "float", REQUIRED, "Start heading, from north, clockwise, deg."),
    Key("ownship", "flight_path_deg", "float", 0.0, "Start flight-path angle, positive climbing, deg."),
    Key("ownship", "goal_m", "vec3", REQUIRED, "Goal (east, north, altitude), m."),
    Key("ownship", "airframe", "str", "f16", "Airframe profile flown by the JSBSim model (a file in `aircraft/`)."),
    Key("intruder", "name", "str", "", "Label of the intruder (default: `intruder<i>`)."),
    Key("intruder", "position_m", "vec3", None, "Start (east, north, altitude), m; required without `trajectory_csv`."),
    Key(
        "intruder",
        "speed_mps",
        "float",
        None,
        "Constant ground speed, m/s; required without `trajectory_csv`.",
        "nonnegative",
    ),
    Key(
        "intruder",
        "heading_deg",
        "float",
        None,
        "Constant heading, from north, clockwise, deg; required without `trajectory_csv`.",
    ),
    Key(
        "intruder",
        "trajectory_csv",
        "str",
        None,
        "A CSV file (relative to the scenario's folder) of times and positions the intruder flies (`t_s,x_m,y_m,z_m`, "
        "optionally `vx_mps,vy_mps,vz_mps`, or `t_s,lat_deg,lon_deg,alt_m`), instead of `position_m`, `speed_mps`, "
        "`heading_deg`, `flight_path_deg` and `turn_rate_deg_s`.",
    ),
    Key("intruder", "flight_path_deg", "float", 0.0, "Constant flight-path angle, deg."),
    Key("intruder", "cooperative", "bool", True, "Broadcasts ADS-B (seen by an ADS-B receiver)."),
    Key(
        "intruder",
        "avoidance",
        "choice",
        "none",
        "The intruder's own law: `none` (it holds its path, as always) or `pncag` / `mvp`: it flies that law "
        "too, on the point mass, against the ownship and every other aircraft, from its start state, bound for "
        "where its straight path would be at `simulation.duration_s` (a straight intruder; the ownship's "
        "`guidance` and `[mvp]` parameters; perfect information; `pncag_fdm.sim.traffic`).",
        choices=("pncag", "mvp", "none"),
    ),
    Key(
        "intruder",
        "turn_rate_deg_s",
        "float",
        0.0,
        "Constant rate of turn, deg/s, positive to the right (clockwise, as the heading); 0 flies straight.",
    ),
    Key(
        "simulation",
        "duration_s",
        "float",
        REQUIRED,
        "Longest flight time; the run ends earlier at the goal, s.",
        "positive",
    ),
    Key("simulation", "dt_s", "float", 0.01, "Integration step of the point-mass model, s.", "positive"),
    Key(
        "simulation",
        "jsbsim_rate_hz",
        "float",
        120.0,
        "JSBSim frame rate, Hz, 20 to 10000; the guidance period is rounded to a whole number of frames.",
        "positive",
    ),
    Key(
        "simulation",
        "along_track",
        "choice",
        "autothrottle",
        "JSBSim: the command's along-track part is flown by the `autothrottle` as an airspeed change (the "
        "paper's Eq. 37), or `drop`ped (the autothrottle holds the airspeed).",
        choices=("drop", "autothrottle"),
    ),
    Key(
        "environment",
        "wind_mps",
        "vec3",
        [0.0, 0.0, 0.0],
        "Constant wind, the velocity of the air (east, north, up), m/s. Both models start with the speed and "
        "heading relative to the air; JSBSim then holds the airspeed, the point-mass model turns its ground "
        "velocity (the ground speed held in navigation mode, |v_rel| in avoidance); the continuous model refuses "
        "a wind.",
    ),
    Key(
        "environment",
        "turbulence_severity",
        "int",
        0,
        "JSBSim turbulence (MIL-HDBK-1797 Tustin model), probability-of-exceedance index 0 (none) to 7.",
        "severity",
    ),
    Key(
        "environment",
        "turbulence_seed",
        "int",
        None,
        "Seed of JSBSim's turbulence generator (default: drawn from the run's seed, a stream of its own).",
        "nonnegative",
    ),
)

SECTIONS = ("", "guidance", "mvp", "uncertainty", "ownship", "intruder", "simulation", "environment")
#: Tables validated by the sensor and tracker configurations (their keys: ``pncag_fdm.sensors.SENSOR_KEYS``,
#: ``pncag_fdm.tracking.TRACKER_KEYS``).
INFORMATION_SECTIONS = ("sensors", "tracker")

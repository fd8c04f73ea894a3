"""NEES of the tracks the law is given, on the MIT LL model's own intruders (turning, climbing, changing speed).

For the first N encounters of a campaign file (MIT LL source), the ownship flies its straight start course
and the campaign's sensor (radar by default) and tracker follow the drawn intruder; at every radar scan
after the track is confirmed the normalised estimation error squared of the *relative* state the law uses,
``e' P^-1 e`` with ``e`` the estimate minus the truth of ``[position, velocity]`` (4 states in 2D, 6 in 3D),
is recorded. A consistent covariance gives a mean NEES of the state count ``n`` and about 2.5 % of samples
above ``chi2.ppf(0.975, n)``; the samples are split by what the intruder was doing over the last 10 s
(``steady``: turn rate under 0.5 deg/s and speed change under 0.2 m/s^2; ``manoeuvring`` otherwise).
One line per figure, for each ``--q`` (the tracker's ``process_noise_psd_m2ps3``): the constant-velocity
filter (``tracker.motion_model = "cv"``), and with ``--adaptive`` its adaptive process noise
(``tracker.adaptive_process_noise``) and with ``--imm`` the IMM (``"imm"``, the default) beside it::

    python scripts/mitll_track_nees.py CONFIG.toml [--encounters 200] [--sensor radar] [--q 0.5 2 8] [--imm]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

import numpy as np
from scipy.stats import chi2

from pncag_fdm.core.errors import PncagError
from pncag_fdm.core.randomness import RunSeeds
from pncag_fdm.core.state import AircraftState
from pncag_fdm.studies.campaign import load_campaign
from pncag_fdm.studies.campaign.drawing import Unstartable, encounter_model, first_start

WINDOW_S = 10.0


def _manoeuvring(intruder, t: float) -> bool:
    if t < WINDOW_S:
        return False
    v0, v1 = np.array(intruder.state_at(t - WINDOW_S).velocity_mps), np.array(intruder.state_at(t).velocity_mps)
    turn = abs(math.remainder(math.atan2(v1[1], v1[0]) - math.atan2(v0[1], v0[0]), 2 * math.pi)) / WINDOW_S
    dspeed = abs(np.linalg.norm(v1) - np.linalg.norm(v0)) / WINDOW_S
    return turn > math.radians(0.5) or dspeed > 0.2 or abs(v1[2] - v0[2]) / WINDOW_S > 0.2


def nees_samples(cfg, encounters: int, sensor: str, tracker_changes: dict, seed_offset: int = 0):
    """``(nees, manoeuvring)`` arrays over the first ``encounters`` of ``cfg`` and the state count."""
    from pncag_fdm.sim.sources import information_source

    model = encounter_model(cfg)
    values, flags = [], []
    n = None
    for i in range(encounters):
        try:
            _, sc, _ = first_start(cfg, i, model)
        except Unstartable:
            continue
        sc = dataclasses.replace(sc, tracker=dataclasses.replace(sc.tracker, **tracker_changes))
        src = information_source(sc, sensor, seed=RunSeeds(cfg.seed + seed_offset + i))
        dim = 3 if sc.guidance.law == "3d" else 2
        n = 2 * dim
        rows = [0, 1, 2, 3, 4, 5] if dim == 3 else [0, 1, 3, 4]
        own0 = sc.ownship.initial_state()
        intr = sc.intruders[0]
        t, dt = 0.0, 1.0
        while t <= sc.duration_s + 1e-9:
            own = AircraftState(
                tuple(p + v * t for p, v in zip(own0.position_m, own0.velocity_mps, strict=True)), own0.velocity_mps
            )
            seen = src(t, own)
            ests = [e for e in src.tracker.estimates(t) if e.truth_id == 0]
            if ests and any(s is not None for s in seen):
                e = ests[0]
                truth = intr.state_at(t)
                x = np.array(list(e.position_m) + list(e.velocity_mps))[rows]
                xt = np.array(list(truth.position_m) + list(truth.velocity_mps))[rows]
                err = x - xt
                p = np.asarray(e.covariance)
                values.append(float(err @ np.linalg.solve(p, err)))
                flags.append(_manoeuvring(intr, t))
            t += dt
    return np.array(values), np.array(flags, bool), n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="a campaign file with encounters.source = 'mit-ll-uncor'")
    ap.add_argument("--encounters", type=int, default=200, help="the first N encounters (default 200)")
    ap.add_argument("--sensor", default="radar", choices=("radar", "adsb", "radar+adsb"))
    ap.add_argument("--q", type=float, nargs="*", default=None,
                    help="process noise PSDs to try, m^2/s^3 (default: the campaign's tracker's)")  # fmt: skip
    ap.add_argument("--adaptive", action="store_true", help="also with tracker.adaptive_process_noise on")
    ap.add_argument("--imm", action="store_true", help="also with tracker.motion_model = 'imm'")
    args = ap.parse_args(argv)
    try:
        cfg = load_campaign(args.config)
        if cfg.source != "mit-ll-uncor":
            raise PncagError(f"{args.config}: key 'encounters.source': expected 'mit-ll-uncor', got {cfg.source!r}")
        if args.encounters < 1:
            raise PncagError(f"--encounters {args.encounters}: expected at least 1")
        qs = [({}, "default q")] if args.q is None else [({"process_noise_psd_m2ps3": q}, f"q {q:g}") for q in args.q]
        runs = [({**c, "motion_model": "cv"}, label + " cv") for c, label in qs]
        if args.adaptive:
            runs += [({**c, "motion_model": "cv", "adaptive_process_noise": True}, label + " cv adaptive")
                     for c, label in qs]  # fmt: skip
        if args.imm:
            runs += [({**c, "motion_model": "imm"}, label + " imm") for c, label in qs]
        for changes, label in runs:
            t0 = time.perf_counter()
            v, man, n = nees_samples(cfg, args.encounters, args.sensor, changes)
            if n is None or not len(v):
                raise PncagError(f"{args.config}: no confirmed track in the first {args.encounters} encounters")
            hi = chi2.ppf(0.975, n)
            for name, m in (("all", np.ones_like(man)), ("steady", ~man), ("manoeuvring", man)):
                if not m.any():
                    continue
                print(f"track NEES/n [{args.sensor}, {label}, {name}]: {v[m].mean() / n:.3f} "
                      f"(median {np.median(v[m]) / n:.3f}, above chi2 97.5 %: {100 * (v[m] > hi).mean():.1f} %, "
                      f"samples {int(m.sum())})")  # fmt: skip
            print(f"wall [{label}]: {time.perf_counter() - t0:.1f} s")
    except PncagError as exc:
        print(f"mitll_track_nees: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

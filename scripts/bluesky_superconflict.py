"""The super-conflict (N aircraft on a circle, all bound for the opposite point) flown headless in BlueSky, the
open ATM simulator, with its own MVP conflict resolution on and off: the peer of ``scripts/traffic_table.py``.

BlueSky is not a dependency of this package: run this script in an environment of its own,

    python -m venv bs && bs/bin/pip install bluesky-simulator
    bs/bin/python scripts/bluesky_superconflict.py --aircraft 2,4,8,16,32,64 --modes off,mvp [--dtlook default]
                                                    [--geo compiled] [--verbose]

Geometry: reference point (lat0, lon0) (default 0 N 0 E), circle radius 50 km,
aircraft k at angle 2*pi*k/N counter-clockwise from east, alt 5490 m,
TAS 150 m/s, heading toward the centre, one waypoint (ADDWPT) at the
diametrically opposite point.  No wind.

All pairwise metrics are evaluated at every simulation step (default simdt
0.05 s), in an equirectangular frame around the reference point.
"""

import argparse
import math
import os
import sys
import time

import numpy as np

RE = 6371000.0  # m, same Earth radius as bluesky.tools.aero.Rearth
FT = 0.3048
NM = 1852.0
KTS = NM / 3600.0


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--aircraft", default="2,4,8,16,32,64", help="comma-separated list of N")
    p.add_argument("--modes", default="off,mvp", help="comma-separated: off (CD on, RESO OFF), mvp (RESO MVP)")
    p.add_argument("--dtlook", default="60", help='CD look-ahead [s]; "default" = do not issue DTLOOK')
    p.add_argument("--tsim", type=float, default=1000.0, help="simulated time [s]")
    p.add_argument("--radius", type=float, default=50000.0, help="circle radius [m]")
    p.add_argument("--alt", type=float, default=5490.0, help="altitude [m]")
    p.add_argument("--tas", type=float, default=150.0, help="true airspeed [m/s]")
    p.add_argument("--rpz", type=float, default=1000.0, help="PZ radius [m]")
    p.add_argument("--ref", default="0,0", help="reference lat,lon [deg]")
    p.add_argument("--actype", default="A320", help="aircraft type")
    p.add_argument(
        "--rmethh", default="BOTH", help='RMETHH argument (BOTH = heading+speed horizontal); "default" = do not issue'
    )
    p.add_argument("--reach", type=float, default=500.0, help="destination reached radius [m]")
    p.add_argument(
        "--geo",
        default="python",
        choices=["python", "compiled"],
        help="BlueSky geo functions used by its CD: python (prefer_compiled=False, "
        "default here) or compiled (_cgeo; BlueSky 1.1.1 default config). "
        "NB the compiled kwikqdrdist_matrix in 1.1.1 returns qdr[j,i]=qdr[i,j] "
        "(not +180) for the self-vs-self matrix used by conflict detection.",
    )
    p.add_argument("--workdir", default=None, help="BlueSky's work folder (default: a temporary one)")
    p.add_argument("--verbose", action="store_true")
    return p.parse_args()


def init_bluesky(workdir, geo="python"):
    os.makedirs(workdir, exist_ok=True)
    import re

    import bluesky

    # Config file = BlueSky's packaged default.cfg, with only prefer_compiled set
    defcfg = os.path.join(os.path.dirname(bluesky.__file__), "resources", "default.cfg")
    with open(defcfg) as f:
        cfg = f.read()
    cfg = re.sub(r"(?m)^prefer_compiled\s*=.*$", f"prefer_compiled = {geo == 'compiled'}", cfg)
    cfgfile = os.path.join(workdir, f"settings_{geo}geo.cfg")
    with open(cfgfile, "w") as f:
        f.write(cfg)
    import bluesky as bs

    bs.init(mode="sim", detached=True, workdir=workdir, configfile=cfgfile)
    from bluesky.tools import geo as bsgeo

    mod = bsgeo.kwikqdrdist_matrix.__module__ or type(bsgeo.kwikqdrdist_matrix).__name__
    print(f"# config {cfgfile}; kwikqdrdist_matrix from {mod}", flush=True)
    return bs


def stack_and_process(bs, cmds, log):
    for c in cmds:
        log.append(c)
        bs.stack.stack(c)
    # process the stack without advancing time
    bs.stack.process()


def run_case(bs, n, mode, args, echo_log):
    from bluesky.tools.aero import vtas2cas
    from bluesky.traffic.asas import ConflictDetection as CD
    from bluesky.traffic.asas import ConflictResolution as CR

    lat0, lon0 = (float(v) for v in args.ref.split(","))
    coslat0 = math.cos(math.radians(lat0))

    def to_xy(lat, lon):
        return (RE * np.radians(lon - lon0) * coslat0, RE * np.radians(lat - lat0))

    def to_latlon(x, y):
        return (lat0 + math.degrees(y / RE), lon0 + math.degrees(x / (RE * coslat0)))

    bs.sim.reset()
    cmds = []
    setup = ["CDMETHOD STATEBASED", f"ZONER {args.rpz / NM:.5f}"]
    if args.dtlook != "default":
        setup.append(f"DTLOOK {float(args.dtlook):g}")
    if mode == "mvp":
        setup.append("RESO MVP")
        if args.rmethh != "default":
            setup.append(f"RMETHH {args.rmethh}")
    else:
        setup.append("RESO OFF")
    stack_and_process(bs, setup, cmds)

    cas = float(vtas2cas(args.tas, args.alt))
    altft = args.alt / FT
    start = np.zeros((n, 2))
    dest = np.zeros((n, 2))
    ids = []
    accmds = []
    for k in range(n):
        th = 2.0 * math.pi * k / n
        x, y = args.radius * math.cos(th), args.radius * math.sin(th)
        start[k] = (x, y)
        dest[k] = (-x, -y)
        hdg = math.degrees(math.atan2(-x, -y)) % 360.0
        lat, lon = to_latlon(x, y)
        dlat, dlon = to_latlon(-x, -y)
        acid = f"AC{k:03d}"
        ids.append(acid)
        accmds.append(f"CRE {acid},{args.actype},{lat:.8f},{lon:.8f},{hdg:.6f},{altft:.3f},{cas / KTS:.5f}")
        accmds.append(f"ADDWPT {acid} {dlat:.8f},{dlon:.8f}")
    stack_and_process(bs, accmds, cmds)

    traf = bs.traf
    assert traf.ntraf == n, f"created {traf.ntraf} aircraft, expected {n}"
    # State check after creation
    info = dict(
        tas0=float(np.mean(traf.tas)),
        alt0=float(np.mean(traf.alt)),
        lnav=bool(np.all(traf.swlnav)),
        cd=CD.selected().__name__,
        cr=CR.selected().__name__,
        rpz=float(traf.cd.rpz_def),
        hpz=float(traf.cd.hpz_def),
        dtlook=float(traf.cd.dtlookahead_def),
        resofach=float(traf.cr.resofach),
        simdt=float(bs.sim.simdt),
        asas_dt=float(bs.settings.asas_dt),
    )
    if mode == "mvp":
        cr = traf.cr
        info.update(
            swresohoriz=cr.swresohoriz, swresospd=cr.swresospd, swresohdg=cr.swresohdg, swresovert=cr.swresovert
        )
    hpz = traf.cd.hpz_def

    # Map sim index -> our index (order of creation is preserved)
    idx = np.array([traf.id.index(a) for a in ids])
    iu = np.triu_indices(n, 1)
    los = np.zeros(len(iu[0]), dtype=bool)
    nmac = np.zeros(len(iu[0]), dtype=bool)
    dmin = np.inf
    flown = np.zeros(n)
    reached = np.zeros(n, dtype=bool)
    t_reach = np.full(n, np.nan)
    prev = np.array(to_xy(traf.lat[idx], traf.lon[idx])).T
    maxdevalt = 0.0
    max_resoactive = 0

    t0 = time.time()
    nsteps = int(round(args.tsim / bs.sim.simdt))
    for _ in range(nsteps):
        bs.sim.step()
        pos = np.array(to_xy(traf.lat[idx], traf.lon[idx])).T
        alt = traf.alt[idx]
        flown[~reached] += np.hypot(*(pos - prev).T)[~reached]
        prev = pos
        newly = (~reached) & (np.hypot(*(pos - dest).T) < args.reach)
        t_reach[newly] = bs.sim.simt
        reached |= newly
        if n > 1:
            dx = pos[:, 0][:, None] - pos[:, 0][None, :]
            dy = pos[:, 1][:, None] - pos[:, 1][None, :]
            dh = np.hypot(dx, dy)[iu]
            dz = np.abs(alt[:, None] - alt[None, :])[iu]
            los |= (dh < args.rpz) & (dz < hpz)
            nmac |= (dh < 152.4) & (dz < 30.48)
            dmin = min(dmin, float(dh.min()))
        maxdevalt = max(maxdevalt, float(np.max(np.abs(alt - args.alt))))
        if mode == "mvp":
            max_resoactive = max(max_resoactive, int(np.sum(traf.cr.active)))
    wall = time.time() - t0

    straight = np.hypot(*(dest - start).T) - args.reach
    if reached.any():
        extra = 100.0 * (flown[reached].sum() / straight[reached].sum() - 1.0)
    else:
        extra = float("nan")
    cd = traf.cd
    res = dict(
        n=n,
        mode=mode,
        los_pairs=int(los.sum()),
        nmac_pairs=int(nmac.sum()),
        min_dist=dmin,
        reached=int(reached.sum()),
        extra_pct=extra,
        wall=wall,
        simt=float(bs.sim.simt),
        bs_confpairs_all=len(cd.confpairs_all),
        bs_lospairs_all=len(cd.lospairs_all),
        bs_conf_unique=len({frozenset(p) for p in cd.confpairs_all}),
        bs_los_unique=len({frozenset(p) for p in cd.lospairs_all}),
        t_reach_max=float(np.nanmax(t_reach)) if reached.any() else float("nan"),
        maxdevalt=maxdevalt,
        max_resoactive=max_resoactive,
        final_lnav=int(np.sum(traf.swlnav)),
        tas_range=(float(traf.tas.min()), float(traf.tas.max())),
        info=info,
    )
    echo_log.append((n, mode, cmds))
    return res


def main():
    args = parse_args()
    ns = [int(v) for v in args.aircraft.split(",") if v]
    modes = [m.strip().lower() for m in args.modes.split(",") if m]
    import tempfile

    bs = init_bluesky(args.workdir or tempfile.mkdtemp(prefix="bluesky-"), args.geo)
    try:
        from importlib.metadata import version

        bsver = version("bluesky-simulator")
    except Exception:
        bsver = "?"
    print(
        f"# BlueSky (bluesky-simulator) {bsver}, ref {args.ref}, "
        f"dtlook {args.dtlook}, RMETHH {args.rmethh}, tsim {args.tsim} s, geo {args.geo}",
        flush=True,
    )
    results = []
    echo_log = []
    for n in ns:
        for mode in modes:
            r = run_case(bs, n, mode, args, echo_log)
            results.append(r)
            print(
                f"# N={n} {mode}: wall {r['wall']:.1f} s, info {r['info']}, "
                f"BlueSky confpairs_all={r['bs_confpairs_all']} "
                f"(unique {r['bs_conf_unique']}), lospairs_all={r['bs_lospairs_all']} "
                f"(unique {r['bs_los_unique']}), last reach t={r['t_reach_max']:.1f} s, "
                f"max |dalt|={r['maxdevalt']:.2f} m, max reso-active={r['max_resoactive']}, "
                f"final swlnav={r['final_lnav']}/{n}, final tas range={r['tas_range']}",
                flush=True,
            )
            if args.verbose and len(echo_log) == 1:
                print("# stack commands (first run):")
                for c in echo_log[0][2]:
                    print("#   " + c)
    print()
    print(
        "| N | CR | los_pairs | nmac_pairs | min_dist_m | reached | extra_path_% "
        "| BS conf (all/uniq) | BS LoS (all/uniq) | wall_s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        print(
            f"| {r['n']} | {'MVP' if r['mode'] == 'mvp' else 'off'} | {r['los_pairs']} "
            f"| {r['nmac_pairs']} | {r['min_dist']:.1f} | {r['reached']}/{r['n']} "
            f"| {r['extra_pct']:.3f} | {r['bs_confpairs_all']}/{r['bs_conf_unique']} "
            f"| {r['bs_lospairs_all']}/{r['bs_los_unique']} | {r['wall']:.1f} |"
        )
    sys.stdout.flush()


if __name__ == "__main__":
    main()

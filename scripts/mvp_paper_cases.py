"""MVP against PNCAG on the paper's three 2D cases, on the point-mass model and on JSBSim.

Prints one Markdown table (separation and manoeuvre of each flight) and, with ``--figure``, draws
the flown tracks of both laws on both models, one panel per case, relative to the intruder.

    python scripts/mvp_paper_cases.py --figure docs/mvp/paper-2d.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run

CASES = ("paper-2d-case1", "paper-2d-case2", "paper-2d-case3")
LAWS = ("pncag", "mvp")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--airframe", default="f16", help="JSBSim airframe profile (default f16)")
    ap.add_argument("--figure", type=Path, help="write the tracks' figure to this PNG")
    args = ap.parse_args(argv)
    print("| case | model | law | min range (m) | min norm. sep. | max accel. cmd (m/s^2) | max lateral dev. (m) "
          "| speed change (m/s) | goal delay (s) |")  # fmt: skip
    print("|" + "---|" * 9)
    tracks = {}
    for case in CASES:
        sc = load_scenario(case)
        for model in ("point-mass", "jsbsim"):
            for law in LAWS:
                r = run(sc, model=model, avoidance=law, airframe=args.airframe if model == "jsbsim" else None)
                s = summarize(r)
                c = r.columns
                speed = np.sqrt(c["own_vx_mps"] ** 2 + c["own_vy_mps"] ** 2 + c["own_vz_mps"] ** 2)
                dv = float(np.max(np.abs(speed - speed[0])))
                label = model if model == "point-mass" else f"jsbsim-{args.airframe}"
                cells = (
                    f"{s['min_horizontal_range_m']:.0f}",
                    f"{s['min_normalized_separation']:.3f}",
                    f"{s['max_accel_cmd_avoidance_mps2']:.2f}",
                    f"{s['max_lateral_deviation_m']:.0f}",
                    f"{dv:.1f}",
                    f"{s['goal_delay_s']:.1f}",
                )
                print(f"| {case} | {label} | {law} | " + " | ".join(cells) + " |", flush=True)
                a = np.sqrt(c["a_cmd_x_mps2"] ** 2 + c["a_cmd_y_mps2"] ** 2 + c["a_cmd_z_mps2"] ** 2)
                tracks[case, label, law] = (c["own_x_m"] - c["int0_x_m"], c["own_y_m"] - c["int0_y_m"], c["t_s"], a)
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, grid = plt.subplots(2, len(CASES), figsize=(12, 7.5))
        axes = grid[0]
        styles = {"pncag": "-", "mvp": "--"}
        for ax, bottom, case in zip(axes, grid[1], CASES, strict=True):
            rp = load_scenario(case).guidance.safety_radius_m
            th = np.linspace(0.0, 2.0 * np.pi, 200)
            ax.fill(rp * np.cos(th) / 1000.0, rp * np.sin(th) / 1000.0, color="0.9", label="safety circle")
            for (cs, label, law), (x, y, t, a) in tracks.items():
                if cs != case:
                    continue
                color = "C0" if label == "point-mass" else "C1"
                ax.plot(x / 1000.0, y / 1000.0, styles[law], color=color, lw=1.2, label=f"{law}, {label}")
                bottom.plot(t, np.minimum(a, 10.0), styles[law], color=color, lw=1.0)
            bottom.set_xlabel("time (s)")
            bottom.set_ylim(0.0, 10.0)
            ax.set_xlim(-6, 6)
            ax.set_ylim(-6, 6)
            ax.set_aspect("equal")
            ax.set_title(case)
            ax.set_xlabel("east of the intruder (km)")
        axes[0].set_ylabel("north of the intruder (km)")
        grid[1][0].set_ylabel("commanded acceleration (m/s^2, clipped at 10)")
        axes[-1].legend(fontsize=7, loc="lower right")
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=80)
        print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The result of one flight: time histories as columns of numpy arrays.

Written by every flight model's loop (:mod:`pncag_fdm.sim.loop`, :mod:`pncag_fdm.sim.continuous`)
and read by the metrics, the plots, the exporters and the run folders (:mod:`pncag_fdm.outputs.runio`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..scenarios.loader import Scenario

OWN_COLUMNS = ("t_s", "own_x_m", "own_y_m", "own_z_m", "own_vx_mps", "own_vy_mps", "own_vz_mps")
COMMAND_COLUMNS = (
    "mode",
    "threat",
    "plane",
    "side",
    "a_h_cmd_mps2",
    "a_v_cmd_mps2",
    "a_cmd_x_mps2",
    "a_cmd_y_mps2",
    "a_cmd_z_mps2",
)
END_REASONS = ("goal", "duration", "stall", "overspeed", "ground", "non-finite", "trim-failure")


def command_row(command, accel_enu) -> tuple:
    """A guidance command as its row of :data:`COMMAND_COLUMNS` (``accel_enu``: the ENU vector flown)."""
    return (
        int(command.mode),
        -1 if command.threat is None else command.threat,
        int(command.plane),
        command.side,
        command.a_h_mps2,
        command.a_v_mps2,
        accel_enu[0],
        accel_enu[1],
        accel_enu[2],
    )


@dataclass(frozen=True)
class SimulationResult:
    """The time histories of one encounter.

    Attributes
    ----------
    scenario:
        The scenario flown.
    model:
        ``"point-mass"``, ``"point-mass-continuous"`` or ``"jsbsim"``.
    columns:
        Column name -> array over the samples, the initial state first: one per
        integration step on the point-mass model, one per ``simulation.dt_s`` grid
        point on the continuous one, one per guidance update on JSBSim. Command
        columns hold the command in force over the interval that ends at the sample
        (on the continuous model: the law evaluated at the sample itself).
    end_reason:
        One of :data:`END_REASONS`.
    info:
        Extra facts about the run (airframe, seeds, ...).

    The result is frozen: its fields are not reassigned; the loop that makes it fills its
    ``columns`` and ``info`` before handing it on.
    """

    scenario: Scenario
    model: str
    columns: dict[str, np.ndarray]
    end_reason: str
    info: dict = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.columns["t_s"]

    def to_csv(self, path: str | Path, rows=None) -> None:
        """Write the columns as CSV, one row per sample (or per index of ``rows``), with a header of column names."""
        names = list(self.columns)
        keep = slice(None) if rows is None else rows
        data = np.column_stack([np.asarray(self.columns[n], dtype=float)[keep] for n in names])
        with open(path, "w", newline="") as fh:
            np.savetxt(fh, data, delimiter=",", fmt="%.12g", header=",".join(names), comments="")


def build_result(
    scenario: Scenario,
    model_name: str,
    rows,
    command_rows: np.ndarray,
    end_reason: str,
    telemetry: Mapping[str, np.ndarray] | None = None,
) -> SimulationResult:
    """The result of a flight: ``rows`` of the ownship, ``command_rows`` and the model's ``telemetry``.

    One row of each per sample; the intruders' true columns are computed from the scenario.
    """
    arr = np.asarray(rows, dtype=float)
    cols = {name: arr[:, i] for i, name in enumerate(OWN_COLUMNS)}
    if len(command_rows) == 0:  # no guidance update before the flight ended
        command_rows = np.zeros((len(arr), len(COMMAND_COLUMNS)))
    for i, name in enumerate(COMMAND_COLUMNS):
        cols[name] = command_rows[:, i]
    t = cols["t_s"]
    for i, intr in enumerate(scenario.intruders):
        pos, vel = intr.track(t)
        for c, axis in enumerate("xyz"):
            cols[f"int{i}_{axis}_m"] = pos[:, c]
        for c, axis in enumerate("xyz"):
            cols[f"int{i}_v{axis}_mps"] = vel[:, c]
    for name, values in (telemetry or {}).items():
        cols[name] = np.asarray(values, dtype=float)[: len(t)]
    return SimulationResult(scenario=scenario, model=model_name, columns=cols, end_reason=end_reason)

"""The JSBSim flight with the law's update compiled: :func:`pncag_fdm.sim.loop.simulate`'s flight, to the bit, at
less Python per guidance update.

Per update the scalar loop asks the law for a :class:`~pncag_fdm.guidance.types.GuidanceCommand`, turns it into
its row and its ENU vector, bounds it at the airframe's seam (:meth:`JSBSimOwnship.bounded`) and projects it into
the autopilot's local geodetic frame (:meth:`JSBSimAircraft.set_command`), each step a Python call on tuples.
:func:`simulate_jsbsim` does all of it in one compiled call (:mod:`.steps`: the law's update, the row, the bound,
the projection) and writes the three properties; the frames, the state's read and projection, the information
source and the result are the scalar loop's own. ``tests/studies/test_compiled_steps.py`` flies both and
demands every column the same floats.

Its laws are those of :func:`.steps.compiled_law` (PNCAG and MVP compiled, the unequipped ownship's navigation);
its model a :class:`~pncag_fdm.fdm.ownship.JSBSimOwnship`. A campaign's JSBSim flights fly it
(:func:`pncag_fdm.studies.campaign.flying.fly_encounter`), as does ``pncag run --compiled-update``.
"""

from __future__ import annotations

import math

import numpy as np

from ...sim.loop import EstimateRecord, finish_result, fly_block, start_flight
from .steps import N_OUT, entries_array, update_into

__all__ = ["simulate_jsbsim"]


def simulate_jsbsim(scenario, model, *, law, model_name: str, intruder_source=None):
    """:func:`pncag_fdm.sim.loop.simulate` of ``scenario`` on the JSBSim ownship ``model``
    (:class:`~pncag_fdm.fdm.ownship.JSBSimOwnship`) with ``law`` (:func:`.steps.compiled_law`'s), the update
    compiled; the same result."""
    update = update_into(law)
    source, own, per_update, total, rows = start_flight(scenario, model, intruder_source)
    ac = model.aircraft
    dt = model.dt_s
    cmds: list[tuple] = []
    record = source.records_estimates
    records = EstimateRecord(scenario)
    seam = np.array(model.command_bounds)
    jac = np.empty(4)
    out = np.empty(N_OUT)
    write = model.write_command
    end_reason = "duration"
    k = 0
    while k < total:
        t = rows[-1][0]
        seen = source(t, own)
        entries, tracks = entries_array(seen)
        jac[:] = ac.jacobian
        (x, y, z), (vx, vy, vz) = own.position_m, own.velocity_mps
        update(out, entries, len(seen), tracks, t, x, y, z, vx, vy, vz, seam, jac)
        o = out.tolist()
        if record:
            records.add(t, seen, None if o[1] < 0.0 else int(o[1]))
        a = (o[10], o[11], o[12])
        if not (math.isfinite(a[0]) and math.isfinite(a[1]) and math.isfinite(a[2])):
            raise ValueError(f"acceleration command must be finite, got {a!r}")  # JSBSimAircraft.set_command's
        write(a, o[9] > 0.0, o[13], o[14], o[15])
        n = min(per_update, total - k)
        block, end_reason = fly_block(scenario, model, rows[-1], n, dt)
        rows.extend(block)
        cmds.append((o[:9], len(block)))
        k += n
        if end_reason != "duration":
            break
        own = model.state()
    return finish_result(scenario, model, model_name, law.name, rows, cmds, end_reason, records if record else None)

"""The campaign files the campaign, sweep, cluster and fault tests share, and how they compare rows.

Not a test module: the tests import it (as they import :mod:`faults`), so that no test file imports
another and a template is written once.
"""

import math

_TEMPLATE = """
origin_lat_deg = 40.0
origin_lon_deg = -75.0

[campaign]
name = "{name}"
encounters = {encounters}
seed = {seed}
avoidance = ["none", "pncag"]
model = "point-mass"

[encounters]
source = "parametric"
hmd_m = [-{hmd_m}, {hmd_m}]
vmd_m = [-50.0, 50.0]
t_cpa_s = [40.0, 60.0]
own_speed_mps = [60.0, 80.0]
intruder_speed_mps = [40.0, 60.0]
relative_heading_deg = [90.0, 270.0]
intruder_vertical_rate_mps = 0.0
own_altitude_m = 1500.0

[guidance]
{guidance}

[simulation]
dt_s = {dt_s}
"""

#: 12 parametric encounters, the 3D law on the point mass (the compiled path on perfect information): the
#: campaign tests' template
PARAMETRIC = _TEMPLATE.format(
    name="small", encounters=12, seed=3, hmd_m=300.0, dt_s=0.025,
    guidance='law = "3d"\nsafety_radius_m = 1300.0\nsafety_half_height_m = 150.0\naltitude_min_m = 300.0\n'
    "altitude_max_m = 4000.0",
)  # fmt: skip
#: 20 parametric encounters, the 2D law on the point mass with perfect information (the compiled path)
SWEEP = _TEMPLATE.format(
    name="tiny-sweep", encounters=20, seed=5, hmd_m=800.0, dt_s=0.01, guidance='law = "2d"\nsafety_radius_m = 1000.0'
)


def row_key(rows):
    """Rows as a sorted list of their (column, value) items, NaN cells left out: equal rows, equal keys."""
    return sorted(
        tuple((k, v) for k, v in sorted(r.items()) if not (isinstance(v, float) and math.isnan(v))) for r in rows
    )

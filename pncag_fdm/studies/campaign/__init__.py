"""Monte Carlo campaigns: many encounters, each flown unequipped and with avoidance, and their statistics.

A campaign is a TOML file:

* ``[campaign]``: ``name``, ``encounters`` (how many), ``seed``, ``avoidance`` (a list of laws, e.g.
  ``["none", "pncag"]``; ``none`` is the baseline of the ratios), ``model`` (``point-mass`` or
  ``jsbsim``), ``sensor`` (``truth`` or a tracked source);
* ``[encounters]``: ``source = "mit-ll-uncor"`` (:func:`pncag_fdm.encounters.pairing.pair_encounter`,
  keys ``own_speed_mps``, ``own_altitude_m``, ``t_cpa_s``, ``duration_s``), ``"parametric"``
  (:mod:`pncag_fdm.encounters.parametric` and its keys) or ``"csv"`` (``file``, relative to the campaign
  file: :mod:`pncag_fdm.encounters.table`);
* the scenario tables (``[guidance]``, ``[simulation]``, ...) as defaults for every flight, and the
  scenario's top-level ``origin_lat_deg``, ``origin_lon_deg``.

Encounter ``i`` is drawn from ``SeedSequence(seed, spawn_key=(i,))`` alone, so results do not depend
on the number of workers or on the order flights finish. Rows are written as chunks finish, as Parquet
part files written atomically under ``DIR/flights/``; run again on the same folder, the campaign flies
only the encounters that have no rows (a folder of another campaign is refused). ``DIR/campaign.json``
holds the statistics (:mod:`pncag_fdm.evaluation.statistics`) per avoidance law, ``DIR/campaign.md`` the laws side
by side (:func:`campaign_table`). Given a Dask scheduler, the
chunks fly on the cluster's workers and this process writes their parts (:mod:`pncag_fdm.studies.cluster`).

The package by role: :mod:`.config` (the file), :mod:`.drawing` (the encounters), :mod:`.flying` (the
flights and a worker's chunks), :mod:`.folder` (the campaign folder and its rows), :mod:`.statistics`,
:mod:`.report` (the table) and :mod:`.run` (a campaign run on an executor).
"""

from .config import (
    CHUNK,
    GUIDANCE_DEFAULTS,
    MAX_DRAWS,
    MODEL_SOURCE_KEYS,
    MODELS,
    REGION_MARGIN,
    SOURCES,
    UNSTARTABLE,
    WELL_CLEAR_MARGIN,
    CampaignConfig,
    campaign_keys,
    encounter_keys,
    load_campaign,
)
from .drawing import Unstartable, draw_census, draw_encounter, draw_spawn_key, encounter_model, first_startable
from .flying import Chunks, fly_encounter, worker_aircraft, write_chunk
from .folder import SOURCE_FILE, campaign_encounter, open_folder, read_rows
from .report import campaign_table
from .run import report_campaign, run_campaign, write_campaign_figures
from .statistics import EVENTS, MANOEUVRE_COLUMNS, summarize_campaign, summarize_rows

__all__ = [
    "CHUNK",
    "CampaignConfig",
    "Chunks",
    "EVENTS",
    "GUIDANCE_DEFAULTS",
    "MANOEUVRE_COLUMNS",
    "MAX_DRAWS",
    "MODELS",
    "MODEL_SOURCE_KEYS",
    "SOURCES",
    "SOURCE_FILE",
    "UNSTARTABLE",
    "campaign_keys",
    "encounter_keys",
    "Unstartable",
    "REGION_MARGIN",
    "WELL_CLEAR_MARGIN",
    "campaign_encounter",
    "campaign_table",
    "draw_census",
    "draw_encounter",
    "draw_spawn_key",
    "encounter_model",
    "first_startable",
    "fly_encounter",
    "load_campaign",
    "open_folder",
    "read_rows",
    "report_campaign",
    "run_campaign",
    "summarize_campaign",
    "summarize_rows",
    "worker_aircraft",
    "write_campaign_figures",
    "write_chunk",
]

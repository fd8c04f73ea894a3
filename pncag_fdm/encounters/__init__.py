"""Encounters for campaigns: MIT Lincoln Laboratory's uncorrelated encounter model (:mod:`.model`)."""

from .model import FPM, KT, EncounterModel, SampledTrack

__all__ = ["FPM", "KT", "EncounterModel", "SampledTrack"]

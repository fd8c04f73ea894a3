"""Named errors of the package.

Every error a user can cause derives from :class:`PncagError`; the CLI turns
these into a one-line message and exit status 2.
"""


class PncagError(Exception):
    """Base class of the errors a user's input or choice can cause."""


class ScenarioError(PncagError):
    """A scenario file or scenario value is invalid.

    The message names the file, the key and what was expected.
    """


class UnknownKeyError(ScenarioError):
    """A key that no table of the file declares; ``key`` is its full dotted name."""

    def __init__(self, message: str, key: str):
        super().__init__(message)
        self.key = key


class StartError(ScenarioError):
    """The scenario's start cannot be flown: an intruder starts inside the ownship's safety region.

    A campaign treats it as a draw that cannot start (``campaign.unstartable``), not as a mistake.
    """


class ProfileError(PncagError):
    """An airframe profile file is invalid or names something that does not exist."""


class TrimError(PncagError):
    """JSBSim could not trim the airframe at the requested condition."""


class EnvelopeExit(PncagError):
    """The aircraft left its flight envelope (stall, overspeed, ground, non-finite state)."""

    def __init__(self, reason: str, message: str, rows=()):
        super().__init__(message)
        self.reason = reason
        #: the samples flown before the exit, ``(t, x, y, z, vx, vy, vz)`` each
        self.rows = list(rows)

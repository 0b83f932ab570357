"""The one exception type users see, and the one warning type.

Every bad input (unknown recipe key, impossible geometry, missing file, ...) raises
`PegrlError` with a one-line message naming the problem; the CLI prints it and exits
non-zero without a traceback.
"""


class PegrlError(ValueError):
    """A user-facing error: the message is one line that names the offending value."""


class PegrlWarning(UserWarning):
    """A user-facing warning (one line; the CLI prints it as `pegrl: warning: ...`), e.g. a
    recipe that uses a key's old name."""

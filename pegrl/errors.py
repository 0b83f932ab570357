"""The one exception type users see.

Every bad input (unknown recipe key, impossible geometry, missing file, ...) raises
`PegrlError` with a one-line message naming the problem; the CLI prints it and exits
non-zero without a traceback.
"""


class PegrlError(ValueError):
    """A user-facing error: the message is one line that names the offending value."""

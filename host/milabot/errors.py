"""The one error type a user sees: a clear one-line message and a non-zero exit, never a traceback."""


class MilabotError(Exception):
    """A problem with the user's input or environment, said in one line."""

    exit_code = 2

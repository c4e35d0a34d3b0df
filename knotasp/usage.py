"""The error every command reports as bad input: one line on stderr, exit status 2."""


class UsageError(Exception):
    """Bad input: one line on stderr, exit status 2."""

"""The one error type that reaches the user as a single line and exit code 2."""


class UserError(Exception):
    """Bad input: the message names the bad value and what would be valid."""

    exit_code = 2

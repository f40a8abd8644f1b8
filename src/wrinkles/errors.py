"""The one error type for bad input.

A :class:`WrinklesError` carries a message meant for the user. The CLI turns it into one line on
stderr and exit code 2 (``cli.main`` alone does that); library callers catch it like any exception.
"""


class WrinklesError(ValueError):
    """Bad input: the message names the problem and is shown to the user as is."""

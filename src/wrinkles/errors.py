"""The error types, and the policy they carry.

- :class:`WrinklesError`: bad input the user can fix (a file, a flag, a value). Its message names
  the problem; the CLI prints it as one line and exits with code 2 (``cli.main`` alone does that).
- ``ValueError`` / ``TypeError``: a programming error in a call to the library API (an unknown
  keyword, an array of the wrong shape from code). A bug in the caller, not bad user input.
- :class:`InternalError`: a bug of ours the user cannot fix (a shader that does not compile or a
  uniform nobody sets). The CLI prints one line asking for a report and exits with code 1; with
  ``--debug`` it shows the traceback. Any other unexpected exception is treated the same way.
"""


class WrinklesError(ValueError):
    """Bad input: the message names the problem and is shown to the user as is.

    The CLI prints it as one line and exits with code 2; the library raises it where the input is
    first validated.

    Parameters
    ----------
    message : str
        One line naming the input and what is wrong with it.
    """


class InternalError(RuntimeError):
    """A bug in wrinkles itself, not in the user's input: exit code 1, traceback under ``--debug``.

    Parameters
    ----------
    message : str
        What went wrong, for the one line the CLI prints.
    """


class ShaderError(InternalError):
    """A GLSL program that does not compile or link, or whose uniforms do not match the renderer."""

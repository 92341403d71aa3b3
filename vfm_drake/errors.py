"""The error type for bad user input: the command line prints its one-line message and
exits with status 2."""


class InputError(ValueError):
    """A user-supplied value is out of range; the message names the field and what is
    allowed."""

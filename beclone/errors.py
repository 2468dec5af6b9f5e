"""The error for bad input: one clear sentence naming the file, the field and what was expected.

The ``beclone`` command prints such errors without a traceback and exits 2.
"""


class BecloneError(Exception):
    """Bad input from a user: a map, a bot spec, a config, a checkpoint, a dataset."""

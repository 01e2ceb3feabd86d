"""Exception and warning types shared by the generator's stages.

Library code raises these and warns with :class:`BeamgenWarning`; only the command-line interface prints
them (one line each) and picks the exit status.
"""


class InputError(Exception):
    """Bad user input (scene file, option, mode count). str(e) is ONE line naming the field and the problem."""


class BeamgenWarning(UserWarning):
    """Something the user should know that does not stop the work (a damaged file regenerated, a nearly
    dependent strain basis, a fallback from C to numpy)."""

"""One exception type per domain; every message names the file, row or field at fault."""


class WeldplaceError(Exception):
    """Base class of every error weldplace raises on purpose."""


class RobotFileError(WeldplaceError, ValueError):
    """A robot description file is malformed or physically impossible."""


class UnsupportedRobotError(WeldplaceError, ValueError):
    """The robot's geometry is outside the family the analytic IK solves."""


class SeamError(WeldplaceError, ValueError):
    """A weld seam (built-in or from a file) is malformed."""


class InputError(WeldplaceError, ValueError):
    """A command-line or API argument is out of range or inconsistent."""


class VibrationError(WeldplaceError, ValueError):
    """An accelerometer recording or its analysis settings are unusable."""

"""Exceptions of the ETHD device model."""


class EthdError(Exception):
    """Base class of the project's errors."""


class KinematicsError(EthdError):
    """A pose is out of reach or singular."""


class ConfigError(EthdError, ValueError):
    """A configuration value (scenario, parameter, scene) is invalid; the message names it."""

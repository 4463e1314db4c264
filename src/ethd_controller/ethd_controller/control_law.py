"""
Control laws by name: the law-specific part of one controller tick.

:class:`ethd_controller.controller.Controller` does what every law shares: input checks, the
Jacobian, the tracking PD of eqs (1), (2) and (5), torque saturation and the output. A law
decides the rest for one tick (:meth:`ControlLaw.compute`): the gain that scales the tracking
torque (the switch's S, the smooth law's beta, 1 for plain tracking), the compensatory term
Delta X of the tracking error (eq 4), the force F_e rendered through J^T (eq 8), the distances
it reports, and beta / switch_gain for the state message.

Adding a law is one new module ``ethd_controller/law_<name>.py`` holding one class::

    @register_law
    class PureTracking(ControlLaw):
        name = 'tracking'
        description = 'PD tracking only, no force display'

        def compute(self, p, inp):
            return LawOutput(1.0, (0.0, 0.0), (0.0, 0.0),
                             inp.d_finger_center - p.finger_radius,
                             inp.d_ring_center - p.ring_radius)

Every ``law_*`` module of the package is imported the first time the registry is asked
(:func:`law_names`, :func:`get_law`), so the new law is then a valid ``mode`` (and a choice of
the node's ``control_mode``). A law may also be registered from anywhere else (a test, a
plug-in) by calling :func:`register_law`. Pure module: no rclpy.
"""

from __future__ import annotations

import importlib
import math
import pkgutil
from typing import TYPE_CHECKING, ClassVar, NamedTuple, TypeVar

if TYPE_CHECKING:
    from ethd_controller.controller import ControllerParams

Vec = tuple[float, float]


class LawInputs(NamedTuple):
    """What a law sees of one tick, after the controller's input checks (all finite)."""

    ring: Vec               # m, X_r/0 by forward kinematics of the encoders
    ring_vel: Vec           # m/s, V_r: J q-dot-hat (the controller's estimate)
    finger: Vec             # m, X_f/0 estimated
    finger_vel: Vec         # m/s, Kalman velocity V_f
    d_finger_center: float  # m, signed distance of the finger centre to the scene (inf: none)
    n_finger: Vec           # unit, into the object, for the finger
    d_ring_center: float    # m, signed distance of the ring centre to the scene (inf: none)
    n_ring: Vec             # unit, into the object, for the ring
    finger_radius: float = math.nan  # m, R_f to use (the fixed or estimated one); NaN: params'


class LawOutput(NamedTuple):
    """What a law decides for one tick."""

    gain: float             # scales the tracking torque tau_t (S, beta, or 1)
    delta_x: Vec            # m, Delta X of eq (5)'s tracking error ((0, 0): none)
    env_force: Vec          # N, F_e, applied as J^T F_e (eq 8)
    d_finger: float         # m, d_f reported in the state
    d_ring: float           # m, d_r reported in the state
    beta: float = math.nan         # reported as ControllerState.beta (NaN: not this law's)
    switch_gain: float = math.nan  # reported as ControllerState.switch_gain


class ControlLaw:
    """
    Base class of a control law; subclasses set ``name`` and ``description``.

    The controller makes one instance when the law becomes the running one (at start or on a
    mode change), so a law may keep state between ticks in its instance.
    """

    #: the ``mode`` / ``control_mode`` value that selects the law
    name: ClassVar[str] = ''
    #: one line, shown with the choices
    description: ClassVar[str] = ''
    #: position in :func:`law_names` (lower first; then by name)
    order: ClassVar[int] = 100
    #: True when F_e acts on the ring's avatar (the wall loop may close on the ring alone,
    #: before the finger is on it: the timing guard's bound is the ring's, not the hand's)
    wall_on_ring: ClassVar[bool] = False

    def check(self, params: ControllerParams) -> None:
        """
        Refuse parameters this law cannot run with (the shared checks are already done).

        :param params: the controller parameters about to take effect.
        :raises ConfigError: naming the bad value.
        """

    def compute(self, params: ControllerParams, inp: LawInputs) -> LawOutput:
        """
        Decide one tick.

        :param params: the controller parameters (gains, radii).
        :param inp: the tick's kinematics and distances.
        :return: the tracking gain, Delta X, F_e, distances and reported gains.
        """
        raise NotImplementedError


L = TypeVar('L', bound=type[ControlLaw])

_LAWS: dict[str, type[ControlLaw]] = {}
_discovered = False


def register_law(cls: L) -> L:
    """
    Register a law class under its ``name`` (usable as a class decorator).

    :param cls: a :class:`ControlLaw` subclass with a non-empty ``name``.
    :return: ``cls``.
    :raises ValueError: the name is empty or taken by another class.
    """
    if not (isinstance(cls, type) and issubclass(cls, ControlLaw)):
        raise ValueError(f'register_law: {cls!r} is not a ControlLaw subclass')
    name = cls.name
    if not name or not isinstance(name, str):
        raise ValueError(f'register_law: {cls.__name__} has no name')
    old = _LAWS.get(name)
    if old is not None and old is not cls:
        raise ValueError(f"register_law: '{name}' is already {old.__module__}.{old.__name__}")
    _LAWS[name] = cls
    return cls


def unregister_law(name: str) -> None:
    """
    Remove a registered law (for tests and plug-ins); unknown names are ignored.

    :param name: the law's name.
    """
    _LAWS.pop(name, None)


def _discover() -> None:
    """Import every ``law_*`` module of this package once (each registers its law)."""
    global _discovered
    if _discovered:
        return
    _discovered = True
    package = importlib.import_module('ethd_controller')
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith('law_'):
            importlib.import_module(f'ethd_controller.{info.name}')


def law_names() -> tuple[str, ...]:
    """
    The registered laws' names, by ``order`` then name.

    :return: e.g. ``('switch', 'smooth')``.
    """
    _discover()
    return tuple(sorted(_LAWS, key=lambda n: (_LAWS[n].order, n)))


def get_law(name: str) -> type[ControlLaw]:
    """
    The law class registered under ``name``.

    :param name: a law's name.
    :return: its class (instantiate it to run it).
    :raises KeyError: no such law.
    """
    _discover()
    return _LAWS[name]


def describe_laws() -> str:
    """
    One line naming every law and its description.

    :return: e.g. ``'switch: ...; smooth: ...'``.
    """
    return '; '.join(f'{n}: {get_law(n).description}' for n in law_names())

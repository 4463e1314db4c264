"""
Bounded YAML: untrusted text parsed with limits on its size, its data and its nesting.

A YAML file can be small and expand to a great deal (aliases of aliases: each use of an anchor
repeats its whole value), or nest so deeply that the parser recurses out of its stack. The
scenario files and the scene files (also set at run time through a node's parameter) are read
through :func:`safe_yaml`: text over ``max_bytes`` is refused before parsing, data of more
than ``max_values`` values (aliases counted at every use) or nested too deeply after. Pure.
"""

from __future__ import annotations

from typing import Any

import yaml

from ethd_device.errors import ConfigError


def check_size(data: Any, where: str, max_values: int) -> None:
    """
    Refuse data of more than ``max_values`` values (an alias counts at every use).

    :raises ConfigError: naming ``where`` and the limit.
    """
    budget = max_values
    stack = [data]
    while stack:
        node = stack.pop()
        budget -= 1
        if budget < 0:
            raise ConfigError(f'{where}: more than {max_values} values')
        if isinstance(node, dict):
            stack.extend(node.keys())
            stack.extend(node.values())
        elif isinstance(node, (list, tuple)):
            stack.extend(node)


def safe_yaml(text: str, where: str, max_bytes: int, max_values: int) -> Any:
    """
    ``yaml.safe_load`` of ``text``, refusing oversized text and data, deep nesting, bad YAML.

    :raises ConfigError: naming ``where`` and why.
    """
    if len(text.encode('utf-8', 'surrogatepass')) > max_bytes:
        raise ConfigError(f'{where}: larger than {max_bytes} bytes')
    try:
        data = yaml.safe_load(text)  # the pure-Python loader: deep nesting raises, not crashes
    except yaml.YAMLError as exc:
        raise ConfigError(f'{where}: not valid YAML ({exc})') from None
    except RecursionError:
        raise ConfigError(f'{where}: nested too deeply') from None
    check_size(data, where, max_values)
    return data

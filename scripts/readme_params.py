"""Regenerate the README's node parameter tables from the nodes' declared specs."""

import importlib
from pathlib import Path
import re

NODES = {'/ethd_ring_driver': 'ethd_ring_driver.ring_driver_node',
         '/ethd_estimator': 'ethd_estimator.estimator_node',
         '/ethd_virtual_env': 'ethd_virtual_env.virtual_env_node',
         '/ethd_controller': 'ethd_controller.controller_node',
         '/ethd_sim': 'ethd_sim.sim_node'}


def row(p) -> str:
    """One table row of a parameter spec."""
    rng = ''
    if p.choices:
        rng = ', '.join(p.choices)
    elif p.lo is not None and p.hi is not None and not isinstance(p.default, bool):
        rng = f'[{p.lo:g}, {p.hi:g}]'
    ro = ' (read-only)' if p.read_only else ''
    return f'| `{p.name}` | `{p.default}` | {rng} | {p.description}{ro} |'


def main() -> None:
    """Rewrite README.md in place."""
    path = Path(__file__).resolve().parents[1] / 'README.md'
    text = path.read_text()
    for node, module in NODES.items():
        specs = importlib.import_module(module).PARAMS
        table = ('| parameter | default | range / choices | description |\n|---|---|---|---|\n'
                 + '\n'.join(row(p) for p in specs) + '\n')
        pat = re.compile(r'(\*\*' + re.escape(node) + r'\*\*\n\n)(\| parameter \|.*?\n)(?=\n)',
                         re.S)
        text, n = pat.subn(lambda m, t=table: m.group(1) + t, text)
        if n != 1:
            raise SystemExit(f'README: no parameter table under **{node}**')
    path.write_text(text)


if __name__ == '__main__':
    main()

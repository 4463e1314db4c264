"""
A sweep's results file: a JSON line per finished run, written as each run ends.

``DIR/sweep_results.jsonl`` holds, per finished grid point, the point (its scenario, overrides
and derived keys: what identifies the run) and its metrics. A sweep stopped half-way (a
signal, a lost cluster, a crash) keeps every line written; ``ethd sweep ... --resume`` reads
them back and runs only the points not in it. Lines of other points (another grid in the
same ``--out``) are kept and ignored; a line cut short by a kill is ignored. Floats go through
JSON unchanged (Python writes the shortest repr that reads back to the same float; NaN and
infinities as ``NaN``/``Infinity``). Pure module: no rclpy.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ethd_device.errors import EthdError

#: the file's name in a sweep's ``--out``
RESULTS_FILE = 'sweep_results.jsonl'


def point_key(point: Any) -> str:
    """What identifies a grid point's run: its scenario, overrides and derived keys (JSON)."""
    return json.dumps({'scenario': point.scenario, 'overrides': list(point.overrides),
                       'derived': [list(d) for d in point.derived]}, sort_keys=True)


def _plain(v: Any) -> Any:
    """A numpy scalar as the Python value it holds (for JSON)."""
    if hasattr(v, 'item'):
        return v.item()
    raise TypeError(f'{type(v).__name__} is not a metric value')


class ResultsFile:
    """The results file of one sweep directory: read what is done, add what finishes."""

    def __init__(self, path: Path) -> None:
        """:param path: ``DIR/sweep_results.jsonl`` (made when the first run is added)."""
        self.path = Path(path)

    def clear(self) -> None:
        """Forget every line (a sweep started afresh)."""
        self.path.unlink(missing_ok=True)

    def load(self, points: list[Any]) -> dict[int, dict[str, Any]]:
        """
        The finished runs among ``points``: grid index -> metrics (``law``, ``value`` set).

        :raises EthdError: the file exists but is not a results file.
        """
        if not self.path.is_file():
            return {}
        where = {point_key(p): i for i, p in enumerate(points)}
        done: dict[int, dict[str, Any]] = {}
        for n, line in enumerate(self.path.read_text().splitlines(), 1):
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut short when the sweep was killed
            if not (isinstance(row, dict) and isinstance(row.get('metrics'), dict)
                    and 'point' in row):
                raise EthdError(f'{self.path}:{n}: not a line of a sweep results file')
            i = where.get(row['point'])
            if i is not None:
                m = row['metrics']
                m['law'], m['value'] = points[i].law, points[i].value
                done[i] = m
        return done

    def add(self, point: Any, metrics: dict[str, Any]) -> None:
        """Append one finished run (flushed: a kill right after keeps it)."""
        line = json.dumps({'point': point_key(point), 'metrics': metrics}, default=_plain,
                          allow_nan=True)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open('a') as f:
            f.write(line + '\n')


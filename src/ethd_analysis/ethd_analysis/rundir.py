"""
Run directories ``DIR/<name>/``: plain names only, and removed only when the tools made them.

A scenario name becomes a directory under ``--out``; a name with a path in it (``../x``,
``/some/dir``) would put results, or the clean-up of an earlier run, outside ``--out``. So names
are plain (letters, digits, ``_``, ``-``, ``.``; not ``.`` or ``..``), and a run directory is
only ever removed when it holds the marker file the tools write into every run directory they
create.
"""

from __future__ import annotations

from pathlib import Path
import re
import shutil

from ethd_device.errors import ConfigError, EthdError

#: Written into every run directory the tools create; only such a directory is removed.
MARKER = '.ethd-run'
_PLAIN = re.compile(r'[A-Za-z0-9_.-]+')


def is_plain_name(name: str) -> bool:
    """True for a plain name: letters, digits, ``_-.``, not ``.`` or ``..``."""
    return bool(_PLAIN.fullmatch(name)) and name not in ('.', '..')


def check_name(name: str, what: str = 'scenario name') -> str:
    """
    ``name`` if it is plain.

    :raises ConfigError: it is not (names it).
    """
    if not isinstance(name, str) or not is_plain_name(name):
        raise ConfigError(f"{what} {name!r}: expected a plain name (letters, digits, '_', '-', "
                          "'.'; not '.' or '..'): it names a directory under --out")
    return name


def fresh_run_dir(out: str | Path, name: str) -> Path:
    """
    Create ``out/name`` for a new run, replacing an earlier run's directory of that name.

    :return: the directory (empty but for the marker).
    :raises ConfigError: ``name`` is not a plain name.
    :raises EthdError: ``out/name`` exists and was not made by the tools (not removed).
    """
    d = Path(out) / check_name(name)
    if d.is_symlink() or (d.exists() and not d.is_dir()):
        raise EthdError(f'{d} exists and is not a run directory: not replacing it')
    if d.exists():
        if (d / MARKER).is_file():
            shutil.rmtree(d)
        elif any(d.iterdir()):
            raise EthdError(f'{d} exists and was not made by ethd (no {MARKER} in it): not '
                            'removing it; remove it yourself or choose another --out')
    d.mkdir(parents=True, exist_ok=True)
    (d / MARKER).write_text('made by ethd: a later run of the same name replaces it\n')
    return d


def claim_out_dir(out: str | Path, files: tuple[str, ...]) -> Path:
    """
    Make ``out`` ready for the tools to write ``files`` into (a sweep's ``--out``).

    A file of that name there is only overwritten when ``out`` holds the marker (the tools made
    it); otherwise nothing is touched. The marker is written into ``out``.

    :return: ``out``.
    :raises EthdError: ``out`` is not a directory, or holds one of ``files`` without the marker.
    """
    d = Path(out)
    if d.exists() and not d.is_dir():
        raise EthdError(f'{d} exists and is not a directory: choose another --out')
    if not (d / MARKER).is_file():
        mine = [f for f in files if (d / f).exists() or (d / f).is_symlink()]
        if mine:
            raise EthdError(f'{d / mine[0]} exists and was not written by ethd (no {MARKER} '
                            f'in {d}): not overwriting it; move it or choose another --out')
    d.mkdir(parents=True, exist_ok=True)
    if not (d / MARKER).is_file():
        (d / MARKER).write_text('made by ethd: a later run writing here replaces its files\n')
    return d

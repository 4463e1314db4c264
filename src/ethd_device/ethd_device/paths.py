"""Where a package's installed data lives: its ament share directory, else the source tree."""

from __future__ import annotations

from pathlib import Path


def package_data(package: str, sub: str, fallback: Path) -> Path:
    """
    ``<share>/<package>/<sub>`` of the installed package if it exists, else ``fallback``.

    :param fallback: the same directory in a source checkout.
    """
    try:
        from ament_index_python.packages import get_package_share_directory
        share = Path(get_package_share_directory(package)) / sub
        if share.is_dir():
            return share
    except (ImportError, LookupError, ValueError):
        pass
    return fallback

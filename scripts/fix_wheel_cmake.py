"""Rewrite the build machine's Python paths in the ROS wheels' exported CMake files."""

from __future__ import annotations

from pathlib import Path
import re
import sys
import sysconfig

import numpy

_PY_INCLUDE = re.compile(r'/opt/python/cp\d+-cp\d+/include/python3\.\d+')
_NP_INCLUDE = re.compile(
    r'/opt/python/cp\d+-cp\d+/lib/python3\.\d+/site-packages/numpy/_core/include'
)


def main(venv: str) -> int:
    """
    Point every exported CMake file of the venv at this interpreter's include directories.

    :param venv: the virtual environment, which is also the ROS prefix.
    :return: process exit code.
    """
    py_include = sysconfig.get_paths()['include']
    np_include = numpy.get_include()
    changed = 0
    for path in Path(venv, 'share').glob('*/cmake/*.cmake'):
        text = path.read_text()
        new = _NP_INCLUDE.sub(np_include, text)
        new = _PY_INCLUDE.sub(py_include, new)
        if new != text:
            path.write_text(new)
            changed += 1
    print(f'fix_wheel_cmake: {changed} file(s) rewritten '
          f'(python {py_include}, numpy {np_include})')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1]))

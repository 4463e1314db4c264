"""Start-up errors end with one line on stderr and exit code 2, never a traceback or code 0."""

import os
from pathlib import Path
import shutil
import subprocess

import pytest


def _executable(pkg: str, exe: str) -> str:
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = Path(prefix) / 'lib' / pkg / exe
        if path.is_file():
            return str(path)
    found = shutil.which(exe)
    if found is None:
        pytest.skip(f'{pkg} {exe} is not installed (run make setup)')
    return found


@pytest.mark.parametrize('ros_args', [
    ['-p', 'alpha:=-1.0'],                  # outside the declared range
    ['-p', 'alpha:=1'],                     # an integer for a double
    ['-p', 'control_mode:=bogus'],          # not one of the choices
    ['--params-file', '/nonexistent/params.yaml'],
    ['--params-file', 'MALFORMED'],
])
def test_bad_start_up_values_exit_2_with_one_line(ros_args, tmp_path):
    if ros_args[-1] == 'MALFORMED':
        bad = tmp_path / 'bad.yaml'
        bad.write_text('garbage: [\n')
        ros_args = [ros_args[0], str(bad)]
    proc = subprocess.run([_executable('ethd_controller', 'controller'), '--ros-args',
                           *ros_args], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2, proc.stderr
    assert 'Traceback' not in proc.stderr + proc.stdout
    errors = [line for line in proc.stderr.splitlines() if line.startswith('error: ')]
    assert len(errors) == 1, proc.stderr

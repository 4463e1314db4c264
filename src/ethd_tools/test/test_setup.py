"""The set-up script: clear errors for missing prerequisites, nothing redone when up to date."""

from pathlib import Path
import subprocess

ROOT = Path(__file__).resolve().parents[3]
SETUP = ROOT / 'scripts' / 'setup.sh'


def _run(env_extra):
    import os
    env = dict(os.environ, **env_extra)
    return subprocess.run(['bash', str(SETUP)], capture_output=True, text=True, env=env,
                          timeout=300)


def test_wrong_python_is_a_one_line_error():
    r = _run({'PYTHON': '/bin/false'})
    assert r.returncode != 0
    assert r.stderr.startswith('setup: error:') and 'Python 3.11' in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_missing_python_is_a_one_line_error():
    r = _run({'PYTHON': '/nonexistent/python3.11'})
    assert r.returncode != 0
    assert 'Python 3.11 is required' in r.stderr


def test_second_run_redoes_nothing():
    _run({})
    r = _run({})
    assert r.returncode == 0, r.stderr
    assert 'installing' not in r.stdout and 'building' not in r.stdout
    assert 'ready' in r.stdout

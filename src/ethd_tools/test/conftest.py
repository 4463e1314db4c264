"""Shared fixture: the four paper experiments, run once per session."""

from pathlib import Path

import pytest


@pytest.fixture(scope='session')
def paper_runs(tmp_path_factory):
    """Run the four scenarios headless into a temp dir; {name: (metrics, recording)}."""
    from ethd_bringup.experiment import run_headless
    from ethd_sim.scenario import PAPER_SCENARIOS
    out = Path(tmp_path_factory.mktemp('paper'))
    runs = {}
    for name in PAPER_SCENARIOS:
        metrics, rec, _ = run_headless(name, out, [])
        runs[name] = (metrics, rec)
    return out, runs

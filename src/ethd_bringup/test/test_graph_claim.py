"""Claims on a namespace are ordered by time then pid; a run with no valid tick is refused."""

from pathlib import Path
import time
import types

import pytest

from ethd_bringup.experiment import NoValidTicks, check_some_valid
from ethd_bringup.graph_claim import claim_name, older_claims, parse_claim


def test_claim_names_round_trip_and_order():
    t = time.time_ns()
    mine = claim_name(t, 200)
    assert parse_claim(mine) == (t, 200)
    assert parse_claim('ethd_sim') is None and parse_claim('ethd_claim_zz_1') is None
    names = [claim_name(t - 10**9, 300), claim_name(t, 100), claim_name(t + 1, 1), mine,
             'ethd_controller']
    older = older_claims(mine, names)
    # a second earlier, and the same moment with a lower pid: older; later ones are not
    assert len(older) == 2 and any('pid 300' in o for o in older) and \
        any('pid 100' in o for o in older)


def _rec(reasons):
    return types.SimpleNamespace(labels={'status_reason': reasons})


def test_a_run_with_no_valid_tick_is_refused():
    d = Path('/tmp/runs/fig12_smooth')
    mixed = 'more than one publisher on /joint_states (2): a second graph?'
    with pytest.raises(NoValidTicks, match=r'no valid tick in 4500 \(4500 INVALID\): more '
                       r'than one publisher on /joint_states \(2\)') as err:
        check_some_valid({'ticks_by_status': {'OK': 0, 'STALE': 0, 'INVALID': 4500}},
                         _rec([mixed] * 4000 + ['stale input'] * 500), d)
    assert err.value.exit_code == 1
    assert '\n' not in str(err.value)
    check_some_valid({'ticks_by_status': {'OK': 1, 'INVALID': 4499}}, _rec([]), d)
    check_some_valid({}, _rec([]), d)  # a bag without controller states: nothing to judge

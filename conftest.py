"""
Test isolation: every test run gets its own ROS domain and discovers on localhost only.

The domain is chosen per pytest process, ``BASE + pid mod COUNT``, so that two runs on one
machine (and two test files run one after the other) do not see each other. ``BASE`` and
``COUNT`` come from :data:`BASE_ENV` and :data:`COUNT_ENV` (default 1 and 100: domains
1..100): give each checkout that runs tests on a shared machine a range of its own, apart from
the domains the machine's other graphs use (e.g. ``ETHD_TEST_DOMAIN_BASE=70
ETHD_TEST_DOMAIN_COUNT=30``). The range must stay within 0..101: above it FastDDS's ports
reach Linux's ephemeral range.
"""

import os

#: the first ROS domain of the tests' range
BASE_ENV = 'ETHD_TEST_DOMAIN_BASE'
#: how many domains the range holds
COUNT_ENV = 'ETHD_TEST_DOMAIN_COUNT'


def _domain() -> int:
    base = int(os.environ.get(BASE_ENV, '1'))
    count = int(os.environ.get(COUNT_ENV, '100'))
    if count < 1 or base < 0 or base + count - 1 > 101:
        raise ValueError(f'{BASE_ENV}={base} {COUNT_ENV}={count}: the ROS domains of the tests '
                         f'must lie within 0..101 (FastDDS ports clear of the ephemeral range)')
    return base + os.getpid() % count


os.environ['ROS_DOMAIN_ID'] = str(_domain())
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

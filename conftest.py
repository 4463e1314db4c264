"""Test isolation: every test run gets its own ROS domain and discovers on localhost only."""

import os

# Chosen per pytest process so that two runs on one machine never see each other; the
# range 1..100 keeps FastDDS's ports clear of Linux's ephemeral range.
os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

"""
The node table of the graph: which executables a graph run starts, by (package, executable).

The node of each executable has the package's name (``/ethd_ring_driver``, ...), the recorder
is ``/ethd_recorder``.
"""

from __future__ import annotations

#: The four processing nodes, started before the sim.
GRAPH = (('ethd_ring_driver', 'ring_driver'), ('ethd_estimator', 'estimator'),
         ('ethd_virtual_env', 'virtual_env'), ('ethd_controller', 'controller'))
#: The sim, started last (it waits for the others before step 0).
SIM = ('ethd_sim', 'sim')
#: The recorder (an ethd_tools executable, started by name).
RECORDER = ('ethd_tools', 'record')
RECORDER_NODE = 'ethd_recorder'

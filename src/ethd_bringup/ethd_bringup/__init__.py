"""ETHD bring-up: node table, params files, processes, graph and experiment runs."""

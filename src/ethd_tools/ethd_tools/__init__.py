"""ETHD tools: the ethd CLI, bags, offline analysis, plots, experiment runner."""

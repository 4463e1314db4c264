"""ETHD controller: switch law (eqs 1-8) and smooth law (eqs 9-10), node."""

"""ETHD offline analysis (pure): metrics, figures, re-run, the paper report."""

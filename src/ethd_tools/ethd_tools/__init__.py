"""ETHD tools: the ethd CLI; recorder, player, parameter client, smoke test, benchmarks."""

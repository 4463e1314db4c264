"""Ring driver: IR proximity sensor model, sim and serial backends, node."""

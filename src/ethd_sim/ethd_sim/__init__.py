"""Simulator of the device, the operator finger and the contact; headless runner."""

"""Five-bar device model: kinematics, dynamics, device constants."""

"""ETHD rclpy helpers shared by the nodes (the algorithms live in the pure packages)."""

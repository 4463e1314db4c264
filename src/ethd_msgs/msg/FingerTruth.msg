# The simulator's ground truth about the operator's finger (sim only; a real device has none).

std_msgs/Header header              # stamp: sim time; frame_id: "base"
uint32 seq                          # counter, +1 per message
geometry_msgs/Point position        # m, true finger centre, base frame
geometry_msgs/Vector3 velocity      # m/s, true finger velocity, base frame
float64 radius                      # m, true finger radius
geometry_msgs/Vector3 contact_force # N, force of the ring on the finger, base frame (zero when apart)
geometry_msgs/Point position_ring   # m, true finger centre in the ring frame (from the true, unquantised ring pose)
geometry_msgs/Point ring_position   # m, true ring centre X_r/0, base frame
geometry_msgs/Point reference       # m, the operator's scripted target position, base frame

# Distances of the finger's and the ring's avatars to the nearest virtual object, 1 kHz.
# Conventions: d > 0 in free space, d < 0 when penetrating; normal points from the avatar's
# centre towards the closest point of the object (into the object).

std_msgs/Header header              # stamp: time of the finger/ring poses used; frame_id: "base"
uint32 seq                          # counter, +1 per message
float64 d_finger                    # m, signed distance of the finger avatar's periphery
                                    # (radius: finger_radius parameter of the virtual env); NaN: no object
float64 d_ring                      # m, signed distance of the ring avatar's periphery (radius R_r); NaN: no object
float64 d_finger_center             # m, signed distance of the finger centre itself; NaN: no object
float64 d_ring_center               # m, signed distance of the ring centre itself; NaN: no object
geometry_msgs/Vector3 normal        # unit, base frame, for the finger's avatar; zero vector: no object
geometry_msgs/Vector3 normal_ring   # unit, base frame, for the ring's avatar; zero vector: no object
geometry_msgs/Point closest_point   # m, base frame, closest object point to the finger centre; NaN: no object
geometry_msgs/Point closest_point_ring  # m, base frame, closest object point to the ring centre; NaN: no object
string object_id                    # id of the nearest object to the finger; "" when none
string object_id_ring               # id of the nearest object to the ring; "" when none
float64 finger_radius               # m, radius used for d_finger
float64 ring_radius                 # m, radius used for d_ring

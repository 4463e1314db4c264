# The virtual environment near the finger: the distances of the finger's and the ring's
# avatars at the finger estimate's time, and the local model of the scene the controller
# evaluates at 1 kHz. Published once per finger estimate (300 Hz) and on every scene change.
# Conventions: d > 0 in free space, d < 0 when penetrating; normal points from the avatar's
# centre towards the closest point of the object (into the object).

std_msgs/Header header              # stamp: the finger estimate's (ethd/finger) it was made for; frame_id: "base"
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
# the local model: exact within reach of the finger and the ring
SceneObject[] objects               # the scene's objects within reach, in scene order
float64 blend_radius                # m, the scene's corner blend (0: the nearest object wins)
float64 reach                       # m, objects whose surface is farther than this from both the
                                    # finger and the ring centre are left out (no force, beta 1)
uint32 scene_version                # +1 per scene loaded (a change of scene)
float64 ramp_scale                  # [0, 1], penetrations of a new scene are scaled by this
                                    # (its force ramping in); 1: no ramp running
float64 ramp_rate                   # 1/s, how fast ramp_scale grows after the stamp (0: none)

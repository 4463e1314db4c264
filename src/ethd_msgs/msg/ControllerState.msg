# State of the ETHD controller at each 1 kHz tick.

std_msgs/Header header              # stamp: tick time; frame_id: "base"
uint32 seq                          # tick counter
string mode                         # "switch" or "smooth"
uint8 status                        # one of:
uint8 STATUS_OK=0                   # torques computed from fresh inputs
uint8 STATUS_STALE=1                # an input is stale or missing: zero torque commanded
uint8 STATUS_INVALID=2              # an input held NaN/inf: zero torque commanded
uint8 STATUS_TIMING=3               # the loop's own timing (tick period, input latency) past its bound: zero torque
string status_reason                # human-readable reason when status != OK
float64 beta                        # smooth law's adaptive gain (eq 9); NaN in switch mode
float64 switch_gain                 # switch law's S = exp(-alpha |F_e|) (eq 3); NaN in smooth mode
float64 d_finger                    # m, d_f/e the law used (with R_f, or R_f,max in smooth mode)
float64 d_ring                      # m, d_r/e the law used
geometry_msgs/Vector3 delta_x       # m, compensatory tracking term (eq 4); zero in smooth mode
geometry_msgs/Vector3 tracking_force    # N, base frame: F_t, operational-space image of the tracking torque
geometry_msgs/Vector3 env_force     # N, base frame: F_e (eq 6 or 10)
geometry_msgs/Point ring_position   # m, base frame, ring centre X_r/0 from the encoders
geometry_msgs/Point finger_position # m, base frame, finger centre X_f/0 as estimated
float64[] torque                    # N.m, joint torques commanded (after saturation)
bool saturated                      # true when a torque limit clipped the command
float64 loop_delay                  # s, averaged effective loop delay (input latency + 1.5 tick periods)
float64 delay_bound                 # s, the loop delay allowed with the running gains (timing_margin x delay margin)
float64 finger_radius_used          # m, R_f the switch law used (finger_radius, or the estimate with finger_radius_source estimated)
float64 finger_radius_estimate      # m, filtered, gated circle-fit radius (NaN until a sample passed the gates)
float64 finger_radius_confidence    # [0, 1], share of recent radius samples that passed the gates
float64 finger_radius_weight        # [0, 1], share of the estimate in finger_radius_used (hand-over ramp)
string finger_radius_status         # why the estimate is not (fully) in use ("" when it is)
float64 port_power                  # W, -F . V_r: power the operator puts into the device port (F = J^-T tau)
float64 port_energy                 # J, the passivity observer's energy of the contact episode (0 out of contact)
uint8 passivity                     # the passivity observer's verdict, one of:
uint8 PASSIVITY_IDLE=0              # no contact episode (no F_e): not observed
uint8 PASSIVITY_PASSIVE=1           # episode energy >= 0
uint8 PASSIVITY_ACTIVE=2            # episode energy < 0: the port returned more energy than it took
uint8 PASSIVITY_INVALID=3           # power or energy NaN/inf or overflowed: observer reset, no damping
float64 passivity_damping           # N.s/m, damping added by the passivity controller this tick (0: none)
string passivity_reason             # why the verdict is invalid ("" otherwise)
# what the law saw of the scene and the finger at this tick (the local model and the
# extrapolated finger estimate)
float64 d_finger_center             # m, signed distance of the finger centre to the scene; NaN: no object
float64 d_ring_center               # m, signed distance of the ring centre to the scene; NaN: no object
geometry_msgs/Vector3 normal        # unit, base frame, into the object, for the finger; zero: no object
geometry_msgs/Vector3 normal_ring   # unit, base frame, into the object, for the ring; zero: no object
geometry_msgs/Point closest_point   # m, base frame, closest object point to the finger centre; NaN: none
geometry_msgs/Point closest_point_ring  # m, base frame, closest object point to the ring centre; NaN: none
string object_id                    # nearest object to the finger ("" when none)
string object_id_ring               # nearest object to the ring ("" when none)
geometry_msgs/Vector3 finger_velocity   # m/s, base frame, V_f as extrapolated to this tick
float64 measurement_age             # s, age of the last proximity measurement at this tick; inf: none
float64 ring_radius                 # m, R_r the laws use

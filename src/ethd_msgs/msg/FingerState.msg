# The finger estimator's Kalman state, published once per proximity scan (300 Hz).
# The consumer (the controller, 1 kHz) extrapolates it to its own tick: position + velocity x
# (tick time - header stamp), the paper's Kalman extrapolation run in the loop that needs it.

std_msgs/Header header          # stamp: time the state below is valid for (the scan's delivery
                                # step: sampling + the sensor latency); frame_id: "base"
uint32 seq                      # estimate counter, +1 per message
bool valid                      # false: no usable measurement yet (all fields below NaN)
geometry_msgs/Point position_ring   # m, finger centre in the ring frame: the last measurement
                                    # (frame FRAME_RING: the filtered X_f/r at the stamp); NaN if none
geometry_msgs/Point position_base   # m, finger centre in the base frame at the stamp; NaN if none
geometry_msgs/Vector3 velocity      # m/s, finger velocity in the base frame; NaN if unknown
float64 radius                  # m, estimated finger radius; NaN where the method gives none
float64 measurement_age         # s, age of the last proximity measurement at the stamp; inf if none
uint8 method                    # estimator used, one of:
uint8 METHOD_POLYGON=0          # centre of the polygon of the contour points (the paper)
uint8 METHOD_CIRCLE_FIT=1       # least-squares circle fit (also estimates the radius)
uint8 sensors_used              # number of sensors that gave a usable distance
float64 fit_residual            # m, RMS geometric residual of the last scan's circle fit; NaN where the method gives none
uint8 frame                     # the Kalman filter's frame, one of:
uint8 FRAME_BASE=0              # X_f/0 filtered: extrapolate position_base with velocity
uint8 FRAME_RING=1              # X_f/r filtered: extrapolate position_ring with velocity_ring
                                # and add the ring's pose and velocity at the tick
geometry_msgs/Vector3 velocity_ring # m/s, FRAME_RING: the filtered V_f/r; FRAME_BASE: NaN
float64[16] covariance          # Kalman covariance of (x, y, vx, vy) in the filter's frame,
                                # row-major, m^2, m^2/s, m^2/s^2; NaN if not valid
geometry_msgs/Point ring_position   # m, base frame, ring centre X_r/0 at the scan (encoders)

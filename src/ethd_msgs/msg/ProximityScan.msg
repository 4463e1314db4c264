# One scan of the ring's IR proximity sensors (raw, uncalibrated), published at 300 Hz.

std_msgs/Header header      # stamp: time the scan was sampled; frame_id: "ring"
uint32 seq                  # scan counter, +1 per scan; gaps mean lost scans
uint16[] counts             # raw proximity counts of each sensor (VCNL4000-like, 0..65535);
                            # 0 means the sensor returned nothing (read error)
float64[] angles            # rad, angle of each sensor on the ring, ring frame, from +x, CCW
float64 ring_radius         # m, radius of the circle the sensors sit on (ring inner radius)

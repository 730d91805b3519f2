# A vehicle profile for `flue plan coverage|reinspect --vehicle FILE` (io/vehicle_profile.h).
# The limits the planner keeps; every key is required, units in the names.
name: inspection quad (caged, 0.25 m footprint radius)
max_speed_mps: 2.0          # horizontal speed the autopilot is set to allow
max_yaw_rate_deg_s: 45      # yaw-rate limit (MPC_YAWRAUTO_MAX on PX4)
battery_time_s: 207         # autonomous flight per battery (paper: 3:27 min)
footprint_radius_m: 0.25    # radius of the cage seen from above: landing and wall clearance
camera_exposure_s: 0.004    # the inspection cameras' exposure: bounds speed by motion blur
wall_clearance_m: 0.5       # least distance the cage keeps from the wall on every segment

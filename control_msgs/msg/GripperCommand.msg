# A gripper setpoint: the opening [m, or the driver's unit] and the most effort to use [N, or the driver's unit].
float64 position
float64 max_effort

# Tolerance of one joint: 0 means the controller's default, -1 means no tolerance.
string name
float64 position  # rad or m
float64 velocity  # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2

# The six learned grasp controls (paper Table I), as applied on the robot.
# Continuous values are what the gripper executes; bins are the policy's discretisation
# (index into the control's bins, or BIN_NONE when the value was not chosen from a bin,
# e.g. a quasi-random design point).

uint8 MODE_PINCH=0
uint8 MODE_BASIC=1
uint8 MODE_WIDE=2
int16 BIN_NONE=-1

float64 theta       # wrist rotation about the approach axis [rad], -pi .. pi
float64 alpha       # approach tilt from the vertical [rad], -10 .. 10 deg
float64 beta        # approach tilt about the second horizontal axis [rad], -30 .. 30 deg
float64 height      # h_G in [0, 1]: z_G = h_G * (H_pc - H_table) + H_table
uint8 mode          # MODE_PINCH, MODE_BASIC or MODE_WIDE
float64 force       # grip force [N], 15 .. 60

# Bin index per control, in the order theta, alpha, beta, height, mode, force.
int16[6] bins

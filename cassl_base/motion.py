"""The grasp trial's motions, the same on the sim and a real robot: approach and lift speeds, the back-off from
the table after a guarded approach, the lift height and the hold before the judge (ROS-free)."""

APPROACH_SPEED = 0.3  # m/s
TABLE_BACKOFF = 0.012  # m back along the approach after stopping on the table (closing first lowers the tips)
LIFT_HEIGHT = 0.12  # m
LIFT_SPEED = 0.4  # m/s
HOLD_TIME = 0.2  # s

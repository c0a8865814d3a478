# What one finger (or the scissor axis) reports: still moving, stopped on an object, or at its command.
int8 status

int8 MOVING=0
int8 OBJECT_DETECTED_OPENING=1
int8 OBJECT_DETECTED_CLOSING=2
int8 AT_REQUESTED_POSITION=3

# The hand's operation mode (the spread of fingers B and C).
int8 mode

int8 BASIC=0
int8 PINCH=1
int8 WIDE=2
int8 SCISSOR=3

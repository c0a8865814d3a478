# All objects detected in one camera frame. header.stamp is the stamp of the RGB image used.

std_msgs/Header header
DetectedObject[] objects

# One object found by background subtraction in the head camera's image.

uint32 id                                  # index of the detection within its frame
sensor_msgs/RegionOfInterest bbox          # bounding box in the RGB image [px]
uint32 mask_area                           # foreground pixels in the mask
geometry_msgs/Point centroid               # 3-D centroid of the object's points in base_link [m]
float64 height_pc                          # H_pc: top of the object's point cloud, z in base_link [m]
float64 table_height                       # H_table: table plane height, z in base_link [m]

/**:
  ros__parameters:
    bag_name: run

# Parameters of the pitch_model node (ros2 run pitch_model model_node --ros-args --params-file ...).
# The ROS route's one choice of pitcher: the optimizer and the analysis take theirs from this node.
pitch_model:
  ros__parameters:
    height: 0.0        # m, standing height; 0: the data file's (pitcher.yaml)
    body_mass: 0.0     # kg, without the ball; 0: the data file's (pitcher.yaml)
    data_file: ""      # empty: the installed share/pitch_model/pitcher.yaml

# franka_msgs/msg/Elbow of franka_ros2 from v0.1.10.
float64[2] position
float64[2] desired_position
float64[2] commanded_position
float64[2] commanded_velocity
float64[2] commanded_acceleration

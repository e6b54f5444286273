# A command for one or more Bento Arm joints. The arrays are parallel, one entry per joint, like
# sensor_msgs/JointState; joints not named keep their last command. A message whose arrays differ in
# length, or that holds NaN/inf, is rejected whole and moves nothing.
uint8 POSITION=0           # go to `position` at the joint's configured default speed
uint8 VELOCITY=1           # move at `velocity` toward the limit in its direction; 0 holds position
uint8 POSITION_VELOCITY=2  # go to `position` at speed |velocity|

Header header
string[] name              # joint names, as in the arm configuration
uint8[] mode               # one of the constants above, per joint
float64[] position         # target joint angle [rad]; unused in VELOCITY mode
float64[] velocity         # joint velocity [rad/s]: signed in VELOCITY, |v| in POSITION_VELOCITY; unused in POSITION

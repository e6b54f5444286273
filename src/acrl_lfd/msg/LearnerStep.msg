# One update of one ACRL learner (one per learned joint), for monitoring and for bags.
Header header              # stamp = time of the update
string joint               # learned joint name
float64[] state            # the normalized state signals the tile coder saw [1, each in 0..1]
float64 mu                 # policy mean [rad/s]
float64 sigma              # policy standard deviation [rad/s]
float64 action             # sampled (bounded) velocity action [rad/s]
float64 reward             # r = -|target - angle| [rad]
float64 value              # critic estimate of the state's value [rad, discounted sum]
float64 td_error           # critic TD error delta [rad]
float64 target             # demonstrated target angle [rad]
float64 angle              # joint angle [rad]

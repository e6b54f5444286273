# The raw state of one Dynamixel servo, as read from its control table in one bus cycle.
string name                # joint name from the arm configuration
uint8 id                   # Dynamixel ID on the bus
uint16 model_number        # control table Model Number, checked against the configuration at start-up
int32 goal_position        # last commanded Goal Position [ticks, 0-4095]
int32 position             # Present Position [ticks, 0-4095]
int32 speed                # Present Speed, signed [raw units: 0.114 rpm (MX P1) or 0.229 rpm (MX P2)]
float64 load               # Present Load as a signed fraction of maximum torque [-1, 1]
float64 voltage            # Present Voltage [V]
float64 temperature        # Present Temperature [degC]
uint8 error                # status packet error bits (Protocol 1.0 layout; hardware error status on 2.0)
uint16 torque_limit        # Torque Limit [raw, 0-1023]; 0 after an alarm shutdown
bool torque_enabled        # Torque Enable as last read
bool moving                # Moving flag as last read
bool alarm                 # an alarm latched this joint out of command until it is cleared
bool stale                 # the last read failed (timeout or corrupt reply); values are from an earlier cycle
uint32 comm_errors         # failed reads of this servo since start-up [count]

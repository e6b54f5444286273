# Which arm the Myo is on and which way its x axis points, from the armband's sync gesture.
uint8 UNKNOWN=0
uint8 RIGHT=1
uint8 LEFT=2
uint8 X_TOWARD_WRIST=1
uint8 X_TOWARD_ELBOW=2

Header header              # stamp = time of the arm-synced event
uint8 arm                  # UNKNOWN, RIGHT or LEFT
uint8 xdir                 # UNKNOWN, X_TOWARD_WRIST or X_TOWARD_ELBOW

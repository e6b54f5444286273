# The camera's stand-in: frames of the Chapter 5 task's objects on a plain background, as a camera on the
# Bento Arm sees them while the user reaches. Read by acrl_lfd.emulator.camera (rendering) only; the
# vision node's colour ranges are in vision.yaml and are not derived from these colours.
# Colours are RGB 0-255; sizes are fractions of the frame height; positions fractions of width/height.

frame:
  width: 640
  height: 480
  background: [196, 192, 184]     # a plain, slightly warm grey wall
  vignette: 0.12                  # darkening towards the corners, as a cheap lens shows
  noise: 4.0                      # sensor noise std [0-255 levels]
  gain: [0.85, 1.1]               # illumination gain drawn per frame
  jitter: 0.04                    # object position jitter per frame (fraction of width/height)

approach:                         # the object grows as the hand nears it (approach 0 -> 1)
  scale: [0.75, 1.25]
  centre_y: [0.55, 0.5]

objects:
  blue_ball:                      # the large blue ball
    shape: ball
    colour: [28, 72, 200]
    size: 0.26                    # radius
  red_sponge:                     # the red sponge: a rectangle with darker pores
    shape: sponge
    colour: [196, 36, 32]
    size: 0.2                     # half height; the half width is 1.6 times this
    pores: 60
  yellow_ball:                    # the small yellow "smiley" ball
    shape: smiley
    colour: [236, 206, 36]
    size: 0.1

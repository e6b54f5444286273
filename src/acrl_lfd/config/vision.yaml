# The Chapter 5 objects as the vision_features node looks for them: HSV colour ranges (hue in degrees,
# saturation and value as fractions), the object signal each one gives (0 is "none"), and the share of
# the frame's pixels an object needs to count as seen. These ranges fit the rendered fixture scene and
# a similar plain background; for a real camera, learn them from labelled frames with
#   python -m acrl_lfd.cli.calibrate_vision --frames <folder> --out <file>   (docs/vision_gvf.md).
# Schema: acrl_lfd.vision.config.
objects:
  - name: blue_ball            # the large blue ball
    id: 1
    hue: [205.0, 245.0]
    saturation: [0.5, 1.0]
    value: [0.25, 1.0]
    min_fraction: 0.02
    display: [0, 90, 255]
  - name: red_sponge           # the red sponge
    id: 2
    hue: [345.0, 15.0]         # wraps through 0
    saturation: [0.35, 1.0]
    value: [0.25, 1.0]
    min_fraction: 0.02
    display: [255, 40, 40]
  - name: yellow_ball          # the small yellow "smiley" ball
    id: 3
    hue: [38.0, 65.0]
    saturation: [0.3, 1.0]
    value: [0.25, 1.0]
    min_fraction: 0.003
    display: [255, 230, 0]
processing:
  downscale: 2                 # count on frames shrunk 2x in each direction
  skip: 0                      # process every frame

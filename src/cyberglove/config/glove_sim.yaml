# glove_sim: the emulated CyberTouch II (cyberglove/emulator). Angles in rad.
sensors: 18                  # 18 or 22 bend sensors
source: synthetic            # synthetic | file (CSV, ~file) | held (~hand topic: set by hand or a virtual subject)
file: ''
synthetic:                   # a bicep-curl demonstration's hand: closes/opens, the wrist flexes/extends
  period: 4.0                # [s] one close-open cycle
  wrist_period: 6.0          # [s] one flex-extend cycle
  finger_range: [0.1, 1.3]   # finger MPJ/PIJ/DIJ angles, open to closed
  thumb_range: [0.0, 0.6]
  wrist_range: [-0.6, 0.6]   # G_WristPitch, extended to flexed
# Each sensor's response: the angle that reads 0 and the angle that reads 1 (bytes 1 and 255).
# config/calibration/glove_sim.cal is this glove's calibration; a unit test keeps the two in step.
sensor_ranges:
  G_ThumbRotate: [-0.5, 1.2]
  G_ThumbMPJ: [-0.5, 1.2]
  G_ThumbIJ: [-0.5, 1.2]
  G_ThumbAb: [-0.5, 0.5]
  G_IndexMPJ: [-0.2, 1.8]
  G_IndexPIJ: [-0.2, 1.8]
  G_IndexDIJ: [-0.2, 1.8]
  G_MiddleMPJ: [-0.2, 1.8]
  G_MiddlePIJ: [-0.2, 1.8]
  G_MiddleDIJ: [-0.2, 1.8]
  G_MiddleIndexAb: [-0.5, 0.5]
  G_RingMPJ: [-0.2, 1.8]
  G_RingPIJ: [-0.2, 1.8]
  G_RingDIJ: [-0.2, 1.8]
  G_RingMiddleAb: [-0.5, 0.5]
  G_PinkieMPJ: [-0.2, 1.8]
  G_PinkiePIJ: [-0.2, 1.8]
  G_PinkieDIJ: [-0.2, 1.8]
  G_PinkieRingAb: [-0.5, 0.5]
  G_PalmArch: [-0.2, 1.0]
  G_WristPitch: [-1.2, 1.2]
  G_WristYaw: [-0.6, 0.6]

# Every effect at once, to see them together: a busy studio whose silhouettes come from background
# subtraction, ceiling lights with shadows, lens distortion, colour imbalance, noise, motion blur
# and synchronisation jitter.
name: studio_effects
seed: 11
fps: 30
rig: {cameras: 8, width: 640, height: 480, focal_px: 600}
studio: {floor: true, walls: true}
subjects: [subject2]
sequences:
  - {name: throw, type: throw, frames: 30}
effects:
  background: {threshold: 30}
  lighting: {lights: 4, height_m: 3.0, radius_m: 1.5, ambient: 0.35}
  lens_distortion: {k1: -0.12, k2: 0.02}
  color_imbalance: {gain_sigma: 0.05, bias_sigma: 4.0}
  noise: {sigma: 2.0}
  motion_blur: {samples: 5, shutter: 0.5}
  sync_jitter: {sigma_ms: 4.0}

# Issue 12's error budget on the rendered quick pool (21 images at 8.2 cm GSD): the ideal world
# (scenes/realism/ideal.yaml) as the base, then each of the consumer drone's error sources
# (scenes/realism/consumer_drone.yaml) switched on alone, then all of them together. The
# reconstruction self-calibrates k1, k2 in every run (the lens source needs it; the others see
# what it does to an undistorted camera); not the focal length, which a nadir block at one height
# cannot determine (f k with every depth x k images the same) and which here is the nominal one.
# Time-based effects scale with 1/GSD: at this study's 8.2 cm pixels the 33 ms readout is 2 px
# and 1/500 s of exposure 0.12 px of smear, ten times less than at the camera's full
# resolution. About 25 minutes on 2 cores.
name: pool_quick_realism_budget
study: ../studies/pool_quick.yaml
set:
  realism: ideal
  reconstruction.refine: [radial]
axes:
  flight.plan.altitude_agl_m: [30]
repetitions: 2
seed: 21
budget_mode: on
budget:
  lens: {flight.effects.distortion: true, flight.camera.distortion: {k1: -0.12, k2: 0.10, k3: -0.02, p1: 0.0008, p2: -0.0005}}
  rolling_shutter: {flight.effects.readout_s: 0.033}
  motion_blur: {flight.effects.exposure_s: 0.002}
  vignetting_gain: {flight.effects.vignetting: 0.3, flight.effects.gain_sigma: 0.05}
  cloud_shadows: {flight.effects.cloud_shadows: {cover: 0.3, size_m: 40, darkness: 0.5, wind_mps: 6, wind_from_deg: 270}}
  noise_jpeg: {flight.effects.noise_sigma: 2.5, flight.effects.jpeg_quality: 85}
  marking: {flight.marking_sigma_px: 1.0}
  gnss_drift: {flight.gnss.bias_walk_m_per_sqrt_s: 0.003}

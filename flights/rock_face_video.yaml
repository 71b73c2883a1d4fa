# Seed 003's video survey of a rock face: a 640 x 480 camera with a 37.5 x 28.6 degree field of
# view filming at 12 fps while flown 24 m along the face of scenes/rock_face.yaml at about 26 m
# range, looking west at the east-facing wall, slightly down.
name: rock_face_video
seed: 5
camera: {preset: video_640}
plan:
  area: extent
  video:
    fps: 12.0
    speed_mps: 1.0
    path_m: [[26.0, -12.0, 4.0], [26.0, 12.0, 4.0]]
    look_azimuth_deg: 270.0
    look_elevation_deg: -5.0
gnss: {mode: dgps}
render: {antialias: 0.1}

# The fast two-epoch study: the terraced pit of scenes/pit_floor_cut.yaml flown twice by
# flights/pit_raycast.yaml (FC6310S at 120 m, ray-cast at 33 cm GSD), the second time after its
# floor was excavated 5 m deep (67,180 m^3). Each flight carries its own noise and its own
# georeferencing draw; trimmed ICP aligns the second onto the first, and the DEM of difference
# gives the excavated volume inside the crest. About 4 minutes on 2 cores (two ray-cast flights of 1.4 M points).
name: pit_floor_cut_raycast
scene: ../pit_floor_cut.yaml
flight: ../../flights/pit_raycast.yaml
simulation: raycast
epoch: floor_cut
cloud: {clip: extent, outliers: none}
dsm: {method: tin}
# Inside the pit's crest (the mine contour): a vertical misregistration of 1 mm over the whole
# 600 m x 520 m extent would move the volume by 312 m^3 (0.5 %); over the pit by a third of it.
volume: {area: mask}

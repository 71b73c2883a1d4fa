<?xml version="1.0" encoding="UTF-8"?>
<document version="1.5.0">
  <chunk label="Chunk 1" enabled="true">
    <sensors next_id="1">
      <sensor id="0" label="FC6310S (8.8mm)" type="frame">
        <resolution width="5472" height="3648"/>
        <calibration type="frame" class="initial"><resolution width="5472" height="3648"/><f>3600</f></calibration>
        <calibration type="frame" class="adjusted"><resolution width="5472" height="3648"/><f>3666.7</f><cx>12.5</cx><cy>-20.25</cy><b1>1.75</b1><k1>-0.012</k1><k2>0.013</k2><k3>-0.002</k3><p1>0.0003</p1><p2>-0.0002</p2></calibration>
      </sensor>
    </sensors>
    <cameras next_id="3" next_group_id="1">
      <group id="0" label="Folder"><camera id="0" sensor_id="0" label="DJI_0001"><transform>1 0 0 0 0 -1 0 -1 0 0 -1 60 0 0 0 1</transform></camera></group>
      <camera id="1" sensor_id="0" label="DJI_0002"><transform>1 0 0 4 0 -1 0 -1 0 0 -1 60 0 0 0 1</transform></camera>
      <camera id="2" sensor_id="0" label="DJI_0003"/>
    </cameras>
    <markers><marker id="0" label="GCP1"><reference x="1000" y="2000" z="100" enabled="true"/></marker></markers>
    <frames><frame id="0"><markers><marker marker_id="0"><location camera_id="0" pinned="true" x="2800.5" y="1700.25"/><location camera_id="1" pinned="true" x="2550" y="1700"/></marker></markers></frame></frames>
    <transform><rotation>1 0 0 0 1 0 0 0 1</rotation><translation>4000000 1000000 4800000</translation><scale>2.5</scale></transform>
    <reference>LOCAL_CS["Local Coordinates (m)"]</reference>
  </chunk>
</document>

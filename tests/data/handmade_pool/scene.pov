// A swimming pool written by hand for POV-Ray 3.7, not by pitlab's scene writer: the images of
// tests/cli/handmade_test.cpp come from this file alone, so that pitlab's survey chain is tried
// on images it did not make (issue 25).
//
// Axes: POV x = east, y = up, z = north (metres; a map view, not mirrored: see the camera).
// The deck is the plane y = 0. The pool is 20 m (east) x 10 m (north), centred on the origin, with
// vertical walls and a floor sloping from 1.0 m deep at the west wall (x = -10) to 2.0 m at the
// east wall (x = +10): its volume below the deck is 20 x 10 x 1.5 = 300 m^3 exactly.
// Targets: 0.8 m discs, 2 mm thick, a 2 x 2 checkerboard whose centre is the surveyed point, at
// the positions listed in tests/cli/handmade_test.cpp.
//
// The camera comes from the command line: Declare=CamE=.. Declare=CamN=.. Declare=CamH=.. and
// Declare=Dir=.. (the focal length in units of the image height: f_px / height_px) and
// Declare=Flip=1 for a camera turned 180 degrees. It looks straight down, north up and east to the
// right (Flip: south up).
#version 3.7;
global_settings { assumed_gamma 1.0 ambient_light rgb 1 }

#ifndef (CamE) #declare CamE = 0; #end
#ifndef (CamN) #declare CamN = 0; #end
#ifndef (CamH) #declare CamH = 40; #end
#ifndef (Dir) #declare Dir = 1.25; #end
#ifndef (Aspect) #declare Aspect = 1.5; #end
#ifndef (Flip) #declare Flip = 0; #end   // 1: the camera turned 180 degrees (a southbound line)
#declare S = (Flip ? -1 : 1);

camera {
  perspective
  location <CamE, CamH, CamN>
  direction <0, -Dir, 0>
  right <S * Aspect, 0, 0>
  up <0, 0, S>
}

light_source { <-1200, 4000, -700> color rgb 1.0 }
background { rgb 0 }

#declare Finish = finish { ambient 0.25 diffuse 0.75 };

// Concrete deck and lawn: granite's multi-scale noise, two colour ranges mixed by a slower bozo.
#declare DeckPigment = pigment {
  bozo turbulence 0.6 scale 3
  pigment_map {
    [0.0 granite scale 0.9 color_map { [0 rgb <0.30, 0.29, 0.26>] [0.5 rgb <0.62, 0.60, 0.55>] [1 rgb <0.22, 0.21, 0.20>] }]
    [1.0 granite scale 1.3 color_map { [0 rgb <0.45, 0.40, 0.30>] [0.6 rgb <0.72, 0.66, 0.52>] [1 rgb <0.32, 0.30, 0.24>] }]
  }
}
// Tiles: the pool's walls and floor, a bluish stone with the same kind of grain.
#declare TilePigment = pigment {
  granite scale 0.8
  color_map { [0 rgb <0.15, 0.30, 0.40>] [0.5 rgb <0.45, 0.62, 0.70>] [1 rgb <0.10, 0.20, 0.28>] }
}

// The floor plane y = -1.5 - 0.05 x, with a unit normal: the solid removed is where
// n . p < d, i.e. above the floor.
#declare N = vnormalize(<-0.05, -1, 0>);
difference {
  box { <-90, -6, -90>, <90, 0, 90> texture { pigment { DeckPigment } finish { Finish } } }
  intersection {
    box { <-10, -5, -5>, <10, 1, 5> }
    plane { N, -1.5 * N.y }
    texture { pigment { TilePigment } finish { Finish } }
  }
}

#declare Target = cylinder {
  <0, 0, 0>, <0, 0.002, 0>, 0.4
  pigment { checker rgb 0.03, rgb 0.97 scale 0.4 }
  finish { ambient 0.3 diffuse 0.8 }
}
// Control (G) and check (C) points, east and north in metres; z = 0.002 (the disc's top).
object { Target translate <-16, 0, -9> }   // G1
object { Target translate <0, 0, -10> }    // G2
object { Target translate <16, 0, -9> }    // G3
object { Target translate <16, 0, 9> }     // G4
object { Target translate <0, 0, 10> }     // G5
object { Target translate <-16, 0, 9> }    // G6
object { Target translate <-22, 0, 0> }    // C1
object { Target translate <22, 0, 0> }     // C2
object { Target translate <0, 0, -16> }    // C3

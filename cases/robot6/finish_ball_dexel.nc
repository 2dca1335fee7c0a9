(Finishing the face of an Al 7075 block with a 10 mm 2-flute ball end mill: a zig-zag raster of)
(three passes along X, 0.5 mm apart, leaving scallops of R - sqrt(R^2 - 0.25^2) = 6.25 um.)
(Workpiece frame: top face Z0, material at X0..10 Y-5..0; the fixture inclines it so that the)
(tool, held vertical by the arm, leans 10 deg towards +X in it: the ball's lowest point sits)
(R (1 - cos 10 deg) = 0.076 mm below the tip, so Z-0.124 cuts 0.2 mm deep, the stock left by)
(roughing. F in mm/min: F1500 is 25 mm/s, 0.05 mm per tooth at S15000. The tool starts at)
(X-20 Y-2.05 Z-0.124: the arm's speed settles (within 0.5 %) over the 18 mm before the block.)
(The stepovers (G0) are beside the block.)
G21 G90 G17
S15000 M3
G1 X14 Y-2.05 Z-0.124 F1500    (pass 1: the full groove, 2.8 mm wide; the spindle ahead)
G0 X14 Y-2.55                  (stepover beside the block)
G1 X-4 Y-2.55 F1500            (pass 2, back: the spindle behind)
G0 X-4 Y-3.05
G1 X14 Y-3.05 F1500            (pass 3)
M5
M30

(The closed pocket of pocket_al7075.nc, entered by a helix instead of a slot from the side: the)
(tool starts 1 mm above the top face, goes over the workpiece, and helixes down at X15 Y-20 on a)
(3 mm radius, 0.6 mm a turn (a 1.8 deg ramp), to Z-1, turns once more at Z-1 to flatten the)
(floor, then mills the pocket's outline as pocket_al7075.nc does and leaves upwards.)
(Workpiece frame: top face Z0, material at X0..60 Y-40..0; the tool starts at X-10 Y-20 Z1.)
G21 G90 G17
S6000 M3
G0 X12 Y-20 Z0.2        (over the helix's start, 0.2 mm above the top face)
G3 X12 Y-20 I3 J0 Z-0.4 F900   (helix: the first turn, into the material from Z0)
G3 X12 Y-20 I3 J0 Z-1   (the second turn, down to the pocket's depth)
G3 X12 Y-20 I3 J0       (a flat turn at Z-1: the floor)
G1 X15 Y-25             (the pocket's outline, as pocket_al7075.nc)
G3 X20 Y-30 I5 J0
G1 X35 Y-30
G3 X40 Y-25 R5
G1 X40 Y-15
G2 X40 Y-5 I0 J5
G1 Z1                   (out of the pocket along the axis)
M5
M30

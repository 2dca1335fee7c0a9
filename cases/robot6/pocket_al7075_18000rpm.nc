(The pocket of pocket_al7075.nc at 18000 rpm instead of 6000, for the joint-compliant arm)
(of pocket_al7075_compliant.toml: a spindle speed where its stability lobes allow 1 mm.)
(Entry slot from the workpiece's left face, R5 corners with I/J and with R, a G2 notch.)
(Workpiece frame: top face Z0, material at X0..60 Y-40..0; the tool starts at X-10 Y-20 Z-1,)
(10 mm before the left face, 1 mm below the top face. F in mm/min: F900 is 15 mm/s.)
G21 G90 G17
S18000 M3
G1 X15 Y-20 Z-1 F900    (entry slot: 15 mm into the material, full immersion)
G1 X15 Y-25             (turn down: slotting on)
G3 X20 Y-30 I5 J0       (R5 corner, centre by I/J)
G1 X35 Y-30
G3 X40 Y-25 R5          (R5 corner, centre by R)
G1 X40 Y-15
G2 X40 Y-5 I0 J5        (a notch: half a circle of 5 mm bulging into the pocket)
M5
M30

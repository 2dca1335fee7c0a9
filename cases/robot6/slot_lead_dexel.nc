(A straight slot 1 mm deep at the tool's tip with the tool leaning 7 deg towards the feed: the)
(workpiece of slot_lead_dexel.toml is pitched by -7 deg about y, so in its frame the tool axis)
(runs sin 7 deg towards +x. The tool starts beside the box's left face, goes down there, and)
(slots along Y-20 from X-7 to X5; its lowest point, the front rim, is R sin 7 deg = 0.61 mm)
(below the tip. Workpiece frame: top face Z0, material at X0..60 Y-40..0.)
G21 G90 G17
S6000 M3
G1 Z-1 F900             (down beside the box: the rim clears its left face)
G1 X5                   (the slot)
M5
M30

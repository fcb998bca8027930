// SPDX-License-Identifier: GPL-2.0-or-later
// A 20 x 10 mm rock on a 40 x 10 mm base, sharing the curve 'interface' (y = 10 mm, 10 <= x <= 30 mm),
// and two separate 5 mm squares 'blocks' above (one physical surface of two regions). Named for
// tests/test_gmsh.py: surfaces rock, base, blocks; curves bottom, interface; point corner.
lc = 2.5e-3;
Point(1) = {0, 0, 0, lc};      Point(2) = {0.04, 0, 0, lc};    Point(3) = {0.04, 0.01, 0, lc};
Point(4) = {0.03, 0.01, 0, lc}; Point(5) = {0.01, 0.01, 0, lc}; Point(6) = {0, 0.01, 0, lc};
Point(7) = {0.03, 0.02, 0, lc}; Point(8) = {0.01, 0.02, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 5}; Line(5) = {5, 6}; Line(6) = {6, 1};
Line(7) = {4, 7}; Line(8) = {7, 8}; Line(9) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4, 5, 6}; Plane Surface(1) = {1};   // base
Curve Loop(2) = {-4, 7, 8, 9};      Plane Surface(2) = {2};   // rock
// blocks: [0, 5] x [25, 30] mm and [35, 40] x [25, 30] mm
Point(11) = {0, 0.025, 0, lc};    Point(12) = {0.005, 0.025, 0, lc}; Point(13) = {0.005, 0.03, 0, lc}; Point(14) = {0, 0.03, 0, lc};
Point(15) = {0.035, 0.025, 0, lc}; Point(16) = {0.04, 0.025, 0, lc}; Point(17) = {0.04, 0.03, 0, lc}; Point(18) = {0.035, 0.03, 0, lc};
Line(11) = {11, 12}; Line(12) = {12, 13}; Line(13) = {13, 14}; Line(14) = {14, 11};
Line(15) = {15, 16}; Line(16) = {16, 17}; Line(17) = {17, 18}; Line(18) = {18, 15};
Curve Loop(3) = {11, 12, 13, 14}; Plane Surface(3) = {3};
Curve Loop(4) = {15, 16, 17, 18}; Plane Surface(4) = {4};
Physical Surface("base") = {1};
Physical Surface("rock") = {2};
Physical Surface("blocks") = {3, 4};
Physical Curve("bottom") = {1};
Physical Curve("interface") = {4};
Physical Point("corner") = {1};

// SPDX-License-Identifier: GPL-2.0-or-later
// A 10 x 10 mm rock 0.2 mm above a 40 x 10 mm base; the base's bottom edge is named for fixing.
lc = 2.5e-3;
Point(1) = {0, 0, 0, lc}; Point(2) = {0.04, 0, 0, lc}; Point(3) = {0.04, 0.01, 0, lc}; Point(4) = {0, 0.01, 0, lc};
Point(5) = {0.015, 0.0102, 0, lc}; Point(6) = {0.025, 0.0102, 0, lc}; Point(7) = {0.025, 0.0202, 0, lc}; Point(8) = {0.015, 0.0202, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};
Physical Surface("base") = {1};
Physical Surface("rock") = {2};
Physical Curve("bottom") = {1};

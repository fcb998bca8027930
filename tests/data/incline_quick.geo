// SPDX-License-Identifier: GPL-2.0-or-later
// Paper 3.2, quick geometry (fdem.cases.incline with height = HEIGHT_QUICK): Block-2, the right
// triangle (0, 0), (h sqrt 3, 0), (0, h) with its 30 deg incline; Block-1, the 10 mm square whose
// lower face lies on the incline from START = 2.5 mm below the top vertex; elements of 2.5 mm.
h = 0.01; L = 0.01; start = 0.0025; lc = 0.0025;
c = Cos(Pi / 6); s = Sin(Pi / 6);
Point(1) = {0, 0, 0, lc}; Point(2) = {h / Tan(Pi / 6), 0, 0, lc}; Point(3) = {0, h, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};
Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};
qx = start * c; qy = h - start * s;                       // Block-1's up-slope lower corner
Point(11) = {qx, qy, 0, lc};                 Point(12) = {qx + L * c, qy - L * s, 0, lc};
Point(13) = {qx + L * c + L * s, qy - L * s + L * c, 0, lc}; Point(14) = {qx + L * s, qy + L * c, 0, lc};
Line(11) = {11, 12}; Line(12) = {12, 13}; Line(13) = {13, 14}; Line(14) = {14, 11};
Curve Loop(2) = {11, 12, 13, 14}; Plane Surface(2) = {2};
Physical Surface("incline") = {1};
Physical Surface("block") = {2};
Physical Curve("slope") = {2};
Physical Curve("ground") = {1};
Physical Curve("sole") = {11};

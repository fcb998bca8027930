// SPDX-License-Identifier: GPL-2.0-or-later
// Parts meant to be bonded, drawn without shared curves: 'left' [0, 10] x [0, 10] mm and 'right'
// [10, 20] x [0, 10] mm at 2.5 mm (their nodes on x = 10 mm coincide: duplicated), 'top'
// [0, 10] x [10, 20] mm at 1.5 mm (its nodes on y = 10 mm do not match left's: non-conforming);
// 'pair' is left and right as one physical surface.
a = 2.5e-3; b = 1.5e-3;
Point(1) = {0, 0, 0, a}; Point(2) = {0.01, 0, 0, a}; Point(3) = {0.01, 0.01, 0, a}; Point(4) = {0, 0.01, 0, a};
Point(5) = {0.01, 0, 0, a}; Point(6) = {0.02, 0, 0, a}; Point(7) = {0.02, 0.01, 0, a}; Point(8) = {0.01, 0.01, 0, a};
Point(9) = {0, 0.01, 0, b}; Point(10) = {0.01, 0.01, 0, b}; Point(11) = {0.01, 0.02, 0, b}; Point(12) = {0, 0.02, 0, b};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Line(9) = {9, 10}; Line(10) = {10, 11}; Line(11) = {11, 12}; Line(12) = {12, 9};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};
Curve Loop(3) = {9, 10, 11, 12}; Plane Surface(3) = {3};
Physical Surface("left") = {1};
Physical Surface("right") = {2};
Physical Surface("top") = {3};
Physical Surface("pair") = {1, 2};
Physical Curve("left_bottom") = {1};
Physical Curve("right_bottom") = {5};

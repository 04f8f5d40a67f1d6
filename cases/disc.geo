// cases/disc.geo: a flat disc of radius R in the plane z = 0 with a central electrode of radius Re (the README's first scene).
// Physical names: the curve "rim" (r = R); the surfaces "electrode" (r <= Re) and "ring" (Re <= r <= R).
// R, Re and the mesh size h can be set from the scene: mesh.options = set.R=0.03 set.h=0.002
If (!Exists(R)) R = 0.02; EndIf     // disc radius [m]
If (!Exists(Re)) Re = 0.01; EndIf   // electrode radius [m]
If (!Exists(h)) h = 0.004; EndIf    // mesh size [m]
Point(1) = {0, 0, 0, h};            // the centre
Point(2) = {Re, 0, 0, h}; Point(3) = {0, Re, 0, h}; Point(4) = {-Re, 0, 0, h}; Point(5) = {0, -Re, 0, h};
Point(6) = {R, 0, 0, h};  Point(7) = {0, R, 0, h};  Point(8) = {-R, 0, 0, h};  Point(9) = {0, -R, 0, h};
Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4}; Circle(3) = {4, 1, 5}; Circle(4) = {5, 1, 2};   // r = Re
Circle(5) = {6, 1, 7}; Circle(6) = {7, 1, 8}; Circle(7) = {8, 1, 9}; Circle(8) = {9, 1, 6};   // r = R
Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1};             // the electrode
Plane Surface(2) = {2, 1};          // the ring: the rim's loop with the electrode as a hole
Physical Curve("rim") = {5, 6, 7, 8};
Physical Surface("electrode") = {1};
Physical Surface("ring") = {2};
Mesh.MeshSizeMax = h;

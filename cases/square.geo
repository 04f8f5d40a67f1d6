// cases/square.geo: unit square [0,1] x [0,1] in the plane z = 0 with named sides and two regions (mesh tests, t112).
//
// Sides (physical curves): "bottom" (y = 0), "right" (x = 1), "top" (y = 1), "left" (x = 0).
// Regions (physical surfaces): "active" (x <= 1/2), "passive" (x >= 1/2); the line x = 1/2 between them is
// an interior curve without a label. Normal +z (curve loops counter-clockwise seen from +z).
// Mesh size h (default 0.25): override with the reader option size=H or set.h=H.
// Run: deshell reads it through ds_mesh_read_gmsh(ctx, "cases/square.geo", k, NULL, &m); meshing takes < 0.1 s.
If (!Exists(h)) h = 0.25; EndIf
Point(1) = {0, 0, 0, h};
Point(2) = {0.5, 0, 0, h};
Point(3) = {1, 0, 0, h};
Point(4) = {1, 1, 0, h};
Point(5) = {0.5, 1, 0, h};
Point(6) = {0, 1, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5};
Curve Loop(1) = {1, 7, 5, 6};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(2) = {2};
Physical Curve("bottom") = {1, 2};
Physical Curve("right") = {3};
Physical Curve("top") = {4, 5};
Physical Curve("left") = {6};
Physical Surface("active") = {1};
Physical Surface("passive") = {2};
Mesh.MeshSizeMax = h;

// cases/wrinkling.geo: half window of the pre-stretched membrane on its frame (paper §5.2): 0 <= x <= a/2, -b/2 <= y <= b/2 in the plane z = 0.
//
// Dimensions of the pre-stretched (frame-held) state, which is the model's reference: a = 60 mm along x, b = 40 mm along y
// (parameters a, b in metres; defaults 0.06, 0.04). Curves (physical): "symx" (x = 0, the symmetry plane), "frame" (x = a/2
// and y = +-b/2, the frame edges). Surface: "window" (normal +z). Mesh: unstructured, size hf at the frame growing linearly to
// h at distance d from it (defaults h = 2.3 mm, hf = 0.8 mm, d = 6 mm; override with set.h=..., set.hf=..., set.d=...). The
// defaults give 1,133 triangles (the paper: 1,138), set.h=0.0015 set.hf=0.0006 2,263 (paper: 2,534 for VHB 9473),
// set.h=0.007 set.hf=0.0035 129 (the tests' coarse mesh).
// Run: deshell run cases/wrinkling.ini (meshed at run time, < 0.5 s).
If (!Exists(a)) a = 0.06; EndIf
If (!Exists(b)) b = 0.04; EndIf
If (!Exists(h)) h = 0.0023; EndIf
If (!Exists(hf)) hf = 0.0008; EndIf
If (!Exists(d)) d = 0.006; EndIf
Point(1) = {0, -b / 2, 0, h};
Point(2) = {a / 2, -b / 2, 0, hf};
Point(3) = {a / 2, b / 2, 0, hf};
Point(4) = {0, b / 2, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Curve("frame") = {1, 2, 3};
Physical Curve("symx") = {4};
Physical Surface("window") = {1};
Field[1] = Distance;
Field[1].CurvesList = {1, 2, 3};
Field[1].NumPointsPerCurve = 200;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = hf;
Field[2].SizeMax = h;
Field[2].DistMin = 0;
Field[2].DistMax = d;
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.MeshSizeMax = h;

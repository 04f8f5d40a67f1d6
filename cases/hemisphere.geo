// cases/hemisphere.geo: quarter of a hemisphere, radius R = 20 (x, y, z >= 0), with named base and symmetry curves (mesh tests, t112).
//
// OpenCASCADE sphere patch 0 <= polar angle <= Pi/2 (from +z), 0 <= azimuth <= Pi/2; the volume and the
// three flat faces of the OCC wedge are deleted, the spherical face is kept (its normal points outward).
// Curves (physical): "base" (z = 0), "symx" (x = 0 plane), "symy" (y = 0 plane); the degenerate curve OCC
// puts at the pole lies in both symmetry boxes and carries no line elements. Surface: "shell".
// Parameters: R (default 20), h = maximum mesh size (default R/4); override with set.R=..., set.h=...
// or the reader option size=H. Gmsh places all nodes (mid-edge ones included) on the sphere.
// Run: ds_mesh_read_gmsh(ctx, "cases/hemisphere.geo", k, NULL, &m); meshing takes < 0.1 s.
SetFactory("OpenCASCADE");
If (!Exists(R)) R = 20; EndIf
If (!Exists(h)) h = R / 4; EndIf
Sphere(1) = {0, 0, 0, R, 0, Pi/2, Pi/2};
e = 1e-3 * R; // well above the OCC bounding-box tolerance (1e-7 absolute) for R in metres
L = R + e;
sb() = Surface In BoundingBox{-L, -L, -e, L, L, e};
sx() = Surface In BoundingBox{-e, -L, -L, e, L, L};
sy() = Surface In BoundingBox{-L, -e, -L, L, e, L};
Delete{ Volume{1}; }
Recursive Delete{ Surface{sb(), sx(), sy()}; }
shell() = Surface{:};
cb() = Curve In BoundingBox{-L, -L, -e, L, L, e};
cx() = Curve In BoundingBox{-e, -L, -L, e, L, L};
cy() = Curve In BoundingBox{-L, -e, -L, L, e, L};
Physical Curve("base") = cb();
Physical Curve("symx") = cx();
Physical Curve("symy") = cy();
Physical Surface("shell") = shell();
Mesh.MeshSizeMax = h;

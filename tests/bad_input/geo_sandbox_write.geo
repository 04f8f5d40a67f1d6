// tests/bad_input/geo_sandbox_write.geo: includes geo_sandbox_write_inc.geo by a computed name (bad_input corpus, geo_sandbox_write.ini)
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};
Include StrCat("geo_sandbox_write", "_inc.geo");
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Curve("left") = {4}; Physical Curve("other") = {1, 2, 3}; Physical Surface("plate") = {1};

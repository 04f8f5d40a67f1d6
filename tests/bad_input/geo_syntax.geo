// tests/bad_input/geo_syntax.geo: not valid Gmsh script (bad_input corpus, geo_syntax.ini)
Point(1) = {0, 0, 0;
Line(1) = {1, 2;

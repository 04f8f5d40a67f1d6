// tests/bad_input/geo_loop.geo: a loop that runs for hours (bad_input corpus, geo_loop.ini)
s = 0;
For i In {1:1e12}
  s = s + i;
EndFor

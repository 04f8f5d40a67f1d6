// tests/bad_input/geo_sandbox_write_inc.geo: writes a file (included by geo_sandbox_write.geo)
f = StrCat("/tmp/", "deshell_geo_sandbox_write_ran");
Printf("written") > f;

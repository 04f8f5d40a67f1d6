// tests/bad_input/geo_sandbox_inc.geo: runs a shell command (included by geo_sandbox.geo)
SystemCall "touch /tmp/deshell_geo_sandbox_ran";

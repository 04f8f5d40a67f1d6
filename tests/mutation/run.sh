#!/bin/sh
# tests/mutation/run.sh: the mutation check (tests/mutation/run.py with Debian's interpreter).
exec /usr/bin/python3 "$(dirname "$0")/run.py" "$@"

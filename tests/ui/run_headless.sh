#!/bin/sh
# Runs a GUI / render test binary under xvfb-run when there is no display
# (CTest uses this as the tests' CROSSCOMPILING_EMULATOR). Listing the tests
# needs no display. Each run starts its search for a free display number at
# a PID-derived one so parallel ctest jobs rarely race for the same server.
for arg in "$@"; do
  case "$arg" in --gtest_list_tests) exec "$@" ;; esac
done
# Under the sanitizer build (tests/sanitize/env.sh), GL tests skip the leak check.
if [ -n "${CUTPOINT_GL_ASAN_OPTIONS:-}" ]; then
  ASAN_OPTIONS="$CUTPOINT_GL_ASAN_OPTIONS"
  export ASAN_OPTIONS
fi
if [ -z "$DISPLAY" ] && command -v xvfb-run >/dev/null 2>&1; then
  exec xvfb-run -a -n $((100 + $$ % 800)) -s "-screen 0 1920x1080x24 -nolisten tcp" "$@"
fi
exec "$@"

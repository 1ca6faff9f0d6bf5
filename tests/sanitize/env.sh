# Sanitizer settings for the hardening build's tests and fuzz runs (sourced
# by .ci/sanitize and .ci/fuzz). Any report fails the run; leaks are
# checked, with suppressions only for the libraries we do not build.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Tests that open a GL context (tests/ui, via run_headless.sh) run without the
# leak check: Mesa unloads its driver (swrast_dri.so) before LeakSanitizer
# runs, so the driver's process-lifetime allocations come back as leaks from
# "<unknown module>" that no suppression can name. Everything else of ASan
# and UBSan stays on for them.
export CUTPOINT_GL_ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"

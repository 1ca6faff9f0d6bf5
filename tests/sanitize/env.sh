# Sanitizer settings for the hardening build's tests and fuzz runs (sourced
# by .ci/sanitize and .ci/fuzz). Any report fails the run; leaks are
# checked, with suppressions only for the libraries we do not build.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"

# Sourced, with the script's arguments, by the one-case scripts that tests/support/case_tests.cmake
# runs as SCRIPT CASE DOMAIN TRAJSWARM PROGRAM DEPLOY_DIR (tests/hostile, tests/security): strict
# mode, processes.sh and plan_results.sh, then $case_name, $domain, $cli, $program (the test's own
# program) and $deploy; FAIL lines name the case.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/processes.sh"
source "$(dirname "${BASH_SOURCE[0]}")/plan_results.sh"
case_name="$1"
domain="$2"
cli="$3"
program="$4"
deploy="$5"
fail_label="$case_name"

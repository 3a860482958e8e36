# Sourced by the CLI tests (tests/cli/*.sh), which are run as TEST.sh TRAJSWARM DEPLOY_DIR ...:
# strict mode; $cli and $deploy from the arguments; $py, Debian's Python (it sees matplotlib);
# $tmp, a temporary directory removed on exit; fail MESSAGE, which exits 1.
set -euo pipefail
cli="$1"
deploy="${2:-}"
py=/usr/bin/python3
tmp=$(mktemp -d /tmp/trajswarm_cli_test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

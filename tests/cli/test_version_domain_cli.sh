#!/usr/bin/env bash
# `trajswarm --version` (CMake project version and git commit) and TRAJSWARM_DOMAIN as the default
# of every --domain (the flag wins; a malformed value is an exit-2 error).
# Usage: test_version_domain_cli.sh TRAJSWARM DEPLOY_DIR
set -euo pipefail
cli="$1"
deploy="$2"
repo=$(cd "$deploy/.." && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }

version=$("$cli" --version)
cmake_version=$(sed -n 's/^project(trajswarm VERSION \([0-9.]*\).*/\1/p' "$repo/CMakeLists.txt")
[ -n "$cmake_version" ] || fail "no version in CMakeLists.txt"
case "$version" in
    "trajswarm $cmake_version (commit "*")") ;;
    "trajswarm $cmake_version") git -C "$repo" rev-parse HEAD >/dev/null 2>&1 \
        && fail "'$version' has no commit although $repo is a git checkout" ;;
    *) fail "--version printed '$version', expected 'trajswarm $cmake_version (commit ...)'" ;;
esac
commit=$(echo "$version" | sed -n 's/.*(commit \([0-9a-f]*\)\(-dirty\)\{0,1\})$/\1/p')
if [ -n "$commit" ]; then
    git -C "$repo" cat-file -e "$commit^{commit}" 2>/dev/null || fail "commit '$commit' is not in $repo"
fi

# Every DDS subcommand names the variable in its help.
for sub in plan watch cancel coordinator worker; do
    "$cli" $sub --help | grep -q "Env:TRAJSWARM_DOMAIN" || fail "$sub --help does not name TRAJSWARM_DOMAIN"
done

expect_usage_error() {
    set +e
    err=$("$cli" "$@" 2>&1 >/dev/null); rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
    echo "$err" | grep -q "TRAJSWARM_DOMAIN" || fail "'$*': message '$err' does not name TRAJSWARM_DOMAIN"
}
TRAJSWARM_DOMAIN=abc expect_usage_error watch --request r
TRAJSWARM_DOMAIN=233 expect_usage_error cancel r
TRAJSWARM_DOMAIN=-1 expect_usage_error plan --scenario "$deploy/scenarios/free.yaml"

# The domain a distributed plan uses, from its log line. No coordinator answers on these domains:
# the plan gives up after its --timeout. Domains 217/218 are used by no other test.
domain_of_plan() {
    "$cli" plan --scenario "$deploy/scenarios/free.yaml" --algorithm pso --seed 1 --timeout 1 "$@" 2>&1 >/dev/null \
        | sed -n "s/.*request '.*' submitted (domain \([0-9]*\)).*/\1/p" | head -1
}
[ "$(TRAJSWARM_DOMAIN=217 domain_of_plan)" = 217 ] || fail "plan did not use TRAJSWARM_DOMAIN=217"
[ "$(TRAJSWARM_DOMAIN=217 domain_of_plan --domain 218)" = 218 ] || fail "--domain 218 did not win over TRAJSWARM_DOMAIN"
[ "$(TRAJSWARM_DOMAIN=abc domain_of_plan --domain 218)" = 218 ] || fail "--domain 218 did not win over a malformed TRAJSWARM_DOMAIN"
[ "$(env -u TRAJSWARM_DOMAIN "$cli" plan --scenario "$deploy/scenarios/free.yaml" --algorithm pso --seed 1 --timeout 1 --domain 218 2>&1 >/dev/null | grep -c "submitted (domain 218)")" = 1 ] || fail "no domain without the variable"
echo "version and domain CLI: all checks passed"

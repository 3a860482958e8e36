#!/usr/bin/env bash
# Robots by name (issue 17): a shipped scenario copied to another folder with
# `robot: {model: kr15}` instead of its relative urdf/limits paths plans, and gives bit for bit
# the result of the original (same URDF, same limits). A model is also found through
# TRAJSWARM_ROBOT_PATH and in share/trajswarm/robots beside the executable (an installed
# layout); an unknown name lists the places searched and the models known; `model` with `urdf`
# is an error; relative urdf paths still resolve from the scenario's folder. No DDS.
# Usage: test_robot_model_cli.sh TRAJSWARM DEPLOY_DIR
source "$(dirname "${BASH_SOURCE[0]}")/../support/cli_test_preamble.sh"
unset TRAJSWARM_ROBOT_PATH

# The copy: robot.urdf and robot.limits replaced by the model's name.
mkdir -p "$tmp/elsewhere"
sed -e 's|^  urdf: ../robots/kr15/kr15.urdf$|  model: kr15|' -e '/^  limits: ..\/robots\/kr15\/kr15_limits.yaml$/d' \
    "$deploy/scenarios/one_obstacle.yaml" >"$tmp/elsewhere/copy.yaml"
grep -q "^  model: kr15$" "$tmp/elsewhere/copy.yaml" || fail "sed did not name the model"
grep -q "urdf:\|limits:" "$tmp/elsewhere/copy.yaml" && fail "the copy still names robot files"

run=(--in-process --algorithm pso --seed 3 --threads 1 --max-evaluations 1200)
rc=0
(cd "$tmp" && env -u TRAJSWARM_ROBOT_PATH "$cli" plan "${run[@]}" --scenario elsewhere/copy.yaml \
    --out "$tmp/copy") >"$tmp/copy.out" 2>"$tmp/copy.log" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || fail "the copy did not plan (exit $rc): $(tail -3 "$tmp/copy.log")"
rc=0
"$cli" plan "${run[@]}" --scenario "$deploy/scenarios/one_obstacle.yaml" --out "$tmp/original" \
    >"$tmp/original.out" 2>"$tmp/original.log" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || fail "the original did not plan (exit $rc)"
"$py" - "$tmp/copy/result.json" "$tmp/original/result.json" <<'PY' || fail "the copy planned differently"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["x"] == b["x"] and a["cost"] == b["cost"], (a["cost"]["total"], b["cost"]["total"])
assert a["trajectory"] == b["trajectory"], (a["trajectory"], b["trajectory"])  # same limits
print("copy with model: kr15 == original:", a["cost"]["total"])
PY

# expect_error MESSAGE-PATTERN CLI-ARGS...: exit 2 and the message.
expect_error() {
    local pattern="$1"; shift
    local rc=0
    err=$("$@" 2>&1 >/dev/null) || rc=$?
    [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2: $err"
    echo "$err" | grep -q -- "$pattern" || fail "'$*': '$err' lacks '$pattern'"
}

# An unknown name: the places searched, the known models, the variable.
sed 's|^  model: kr15$|  model: kr16|' "$tmp/elsewhere/copy.yaml" >"$tmp/elsewhere/unknown.yaml"
expect_error "no robot model 'kr16'" "$cli" evaluate --scenario "$tmp/elsewhere/unknown.yaml"
expect_error "known models: kr15" "$cli" evaluate --scenario "$tmp/elsewhere/unknown.yaml"
expect_error "$deploy/robots" "$cli" evaluate --scenario "$tmp/elsewhere/unknown.yaml"
expect_error "TRAJSWARM_ROBOT_PATH" "$cli" evaluate --scenario "$tmp/elsewhere/unknown.yaml"
expect_error "(line 5)" "$cli" evaluate --scenario "$tmp/elsewhere/unknown.yaml"
sed 's|^  model: kr15$|  model: ../kr15|' "$tmp/elsewhere/copy.yaml" >"$tmp/elsewhere/path.yaml"
expect_error "is not a model name" "$cli" evaluate --scenario "$tmp/elsewhere/path.yaml"
sed 's|^  model: kr15$|  model: kr15\n  urdf: kr15.urdf|' "$tmp/elsewhere/copy.yaml" >"$tmp/elsewhere/both.yaml"
expect_error "either 'model'" "$cli" evaluate --scenario "$tmp/elsewhere/both.yaml"

# TRAJSWARM_ROBOT_PATH (colon-separated; the first directory holding the model wins).
mkdir -p "$tmp/path_a" "$tmp/path_b/myarm"
cp "$deploy/robots/kr15/kr15.urdf" "$tmp/path_b/myarm/myarm.urdf"
cp "$deploy/robots/kr15/kr15_limits.yaml" "$tmp/path_b/myarm/myarm_limits.yaml"
sed 's|^  model: kr15$|  model: myarm|' "$tmp/elsewhere/copy.yaml" >"$tmp/elsewhere/myarm.yaml"
expect_error "known models: kr15" "$cli" evaluate --scenario "$tmp/elsewhere/myarm.yaml"
TRAJSWARM_ROBOT_PATH="$tmp/path_a:$tmp/path_b" "$cli" evaluate --scenario "$tmp/elsewhere/myarm.yaml" \
    >"$tmp/myarm.json" || fail "model myarm not found through TRAJSWARM_ROBOT_PATH"
"$cli" evaluate --scenario "$deploy/scenarios/one_obstacle.yaml" >"$tmp/kr15.json"
cmp -s "$tmp/myarm.json" "$tmp/kr15.json" || fail "myarm (a copy of kr15) evaluates differently"
TRAJSWARM_ROBOT_PATH="$tmp/path_a" expect_error "known models: kr15" "$cli" evaluate --scenario "$tmp/elsewhere/myarm.yaml"
TRAJSWARM_ROBOT_PATH="$tmp/path_a" expect_error "$tmp/path_a, " "$cli" evaluate --scenario "$tmp/elsewhere/myarm.yaml"

# An installed layout: PREFIX/bin/trajswarm finds PREFIX/share/trajswarm/robots.
mkdir -p "$tmp/prefix/bin" "$tmp/prefix/share/trajswarm/robots"
cp "$cli" "$tmp/prefix/bin/trajswarm"
cp -r "$tmp/path_b/myarm" "$tmp/prefix/share/trajswarm/robots/"
"$tmp/prefix/bin/trajswarm" evaluate --scenario "$tmp/elsewhere/myarm.yaml" >"$tmp/installed.json" \
    || fail "model myarm not found beside the executable"
cmp -s "$tmp/installed.json" "$tmp/kr15.json" || fail "installed myarm evaluates differently"

# urdf: still resolves from the scenario's folder.
mkdir -p "$tmp/tree/scenarios" "$tmp/tree/robots"
cp -r "$deploy/robots/kr15" "$tmp/tree/robots/"
cp "$deploy/scenarios/one_obstacle.yaml" "$tmp/tree/scenarios/"
(cd / && "$cli" evaluate --scenario "$tmp/tree/scenarios/one_obstacle.yaml") >"$tmp/tree.json" \
    || fail "relative urdf from the scenario's folder"
cmp -s "$tmp/tree.json" "$tmp/kr15.json" || fail "the tree copy evaluates differently"
echo "robot model CLI: all checks passed"

# Sourced by the multi-process tests that compare a distributed plan with `plan --in-process`.
# Needs $py and fail (tests/support/processes.sh).

# expect_same_result REF_DIR OUT_DIR WHAT: OUT_DIR's result.json (timings, thread counts and
# request ids aside), history.csv and trajectory.csv are those of REF_DIR; fails naming WHAT and
# the file that differs.
expect_same_result() {
    "$py" - "$1/result.json" "$2/result.json" <<'PY' || fail "$3: result.json differs"
import json, re, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items()
                if not re.search(r"seconds|threads|request_id|per_second", k)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
sys.exit(0 if a == b else 1)
PY
    cmp -s "$1/history.csv" "$2/history.csv" || fail "$3: history.csv differs"
    cmp -s "$1/trajectory.csv" "$2/trajectory.csv" || fail "$3: trajectory.csv differs"
}

#!/usr/bin/env bash
# Every `trajswarm <command> ... --flag` written in README.md and docs/*.md names a flag that the
# matching `trajswarm <command> --help` lists: the docs may not drift from the code.
set -euo pipefail
cli="$1"
deploy="$2"
root="$(cd "$deploy/.." && pwd)"
/usr/bin/python3 - "$cli" "$root" <<'PY'
import re, subprocess, sys, pathlib
cli, root = sys.argv[1], pathlib.Path(sys.argv[2])
top = subprocess.run([cli, "--help"], capture_output=True, text=True).stdout
commands = set(re.findall(r"^\s{2}([a-z]+)\s", top.split("SUBCOMMANDS:")[-1], re.M))
assert {"robot", "evaluate", "plan"} <= commands, commands
nested = {"robot": {"info", "fk", "ik"}}
help_cache = {}
def help_of(words):
    key = tuple(words)
    if key not in help_cache:
        help_cache[key] = subprocess.run([cli, *words, "--help"], capture_output=True, text=True).stdout
    return help_cache[key]
checked, missing = 0, []
files = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
for path in files:
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        for m in re.finditer(r"trajswarm\s+([a-z]+)((?:\s+[a-z]+)?)([^`|\n]*)", line):
            command = m.group(1)
            if command not in commands:
                continue
            words = [command]
            sub = m.group(2).strip()
            rest = m.group(3)
            if command in nested and sub in nested[command]:
                words.append(sub)
            elif sub:
                rest = sub + rest
            # Stop at the next command of another program on the same line.
            rest = re.split(r"\s(?:&&|;|\|)\s|build/tests/|fastdds\s", rest)[0]
            for flag in re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", rest):
                checked += 1
                if flag not in help_of(words):
                    missing.append(f"{path.relative_to(root)}:{lineno}: '{' '.join(words)} {flag}'")
print(f"checked {checked} documented flags")
if missing:
    print("flags named in the docs but missing from --help:\n  " + "\n  ".join(missing))
    sys.exit(1)
assert checked >= 10, "too few documented flags found: the parser is broken"
PY
echo "docs flags: all documented flags exist"

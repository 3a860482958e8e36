#!/usr/bin/env python3
"""Checks the layering of the core (docs/architecture.md) on the includes themselves.

- a folder of common/include/trajswarm/ (and its mirror in common/src/) includes only itself and
  the folders below it (ALLOWED);
- third-party headers only where the concern needs them (THIRD_PARTY): no FCL outside collision/,
  no urdfdom outside robot/, yaml-cpp only in robot/ (limits) and problem/, nothing of Eigen but Eigen/Core in
  optim/, no threads in optim/, no DDS anywhere in the core;
- services/protocol/ and services/support/ include nothing of the coordinator or the CLI, and
  the CLI includes only the coordinator's public header and checkpoint store;
- no include cycle between the project's files (common, services, workers, tests);
- no source file (C++, Python, shell or CMake) of common/, services/, workers/, tests/ or deploy/
  longer than MAX_LINES.
Prints every violation and exits 1 if there is any, 0 otherwise.

Usage: check_layering.py [REPO_ROOT]
"""
import os
import re
import sys

ALLOWED = {
    "core": set(),
    "spatial": set(),
    "robot": {"core", "spatial"},
    "collision": {"core", "spatial"},
    "path": {"core", "spatial"},
    "problem": {"core", "spatial", "robot", "collision", "path"},
    "optim": {"core"},
    "planning": {"core", "spatial", "robot", "collision", "path", "problem", "optim"},
    "control": {"core", "spatial", "robot", "collision", "path", "problem", "optim"},
}

# (pattern of an angle-bracket include, the folders that may use it)
THIRD_PARTY = [
    (re.compile(r"^fcl/"), {"collision"}),
    (re.compile(r"^(urdf|urdf_parser|urdf_model|console_bridge)/"), {"robot"}),
    (re.compile(r"^yaml-cpp/"), {"robot", "problem"}),
    (re.compile(r"^Eigen/(?!Core$)"), set(ALLOWED) - {"optim", "core"}),
    (re.compile(r"^Eigen/"), set(ALLOWED) - {"core"}),
    (re.compile(r"^(thread|mutex|condition_variable|future|atomic)$"), set(ALLOWED) - {"optim"}),
    (re.compile(r"^(fastdds|fastrtps|fastcdr)/"), set()),
]

# Services: the protocol and the process support are shared by the coordinator and its clients, so
# they include neither; the CLI uses the coordinator only through its public header (and its
# checkpoint store, for `coordinator --list`-style commands).
SERVICE_RULES = [
    ("services/protocol/", ("coordinator/", "cli/", "workers/")),
    ("services/support/", ("coordinator/", "cli/", "workers/", "protocol/")),
]
CLI_MAY_INCLUDE_FROM_COORDINATOR = {"coordinator/coordinator.hpp", "coordinator/checkpoint.hpp"}

MAX_LINES = 600
# The line limit holds for every source of these folders, in C++, Python, shell or CMake.
LINE_LIMIT_FOLDERS = ("common", "services", "workers", "tests", "deploy")
LINE_LIMIT_SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".py", ".sh", ".cmake")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")


def core_folder(relative):
    """The concern a core file belongs to ('optim' for optim/algorithms too), or None."""
    for prefix in ("common/include/trajswarm/", "common/src/"):
        if relative.startswith(prefix):
            rest = relative[len(prefix):]
            if "/" in rest:
                folder = rest.split("/", 1)[0]
                if folder in ALLOWED:
                    return folder
    return None


def project_files(root):
    for top in ("common", "services", "workers", "tests"):
        for directory, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [d for d in dirs if d not in ("build", "corpus")]
            for name in files:
                if name.endswith(SOURCE_SUFFIXES):
                    yield os.path.relpath(os.path.join(directory, name), root)


def line_limited_files(root):
    for top in LINE_LIMIT_FOLDERS:
        for directory, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [d for d in dirs if d not in ("build", "corpus", "__pycache__")]
            for name in files:
                if name.endswith(LINE_LIMIT_SUFFIXES) or name == "CMakeLists.txt":
                    yield os.path.relpath(os.path.join(directory, name), root)


def include_roots(root):
    roots = [os.path.join(root, "common", "include"), os.path.join(root, "common", "dds", "include"),
             os.path.join(root, "services"), os.path.join(root, "workers")]
    return roots


def resolve(root, relative, quoted):
    here = os.path.dirname(os.path.join(root, relative))
    for base in [here] + include_roots(root):
        candidate = os.path.normpath(os.path.join(base, quoted))
        if os.path.isfile(candidate):
            return os.path.relpath(candidate, root)
    return None


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), "..", ".."))
    problems = []
    for relative in sorted(line_limited_files(root)):
        with open(os.path.join(root, relative), encoding="utf-8", errors="replace") as handle:
            count = sum(1 for _ in handle)
        if count > MAX_LINES:
            problems.append(f"{relative}: {count} lines (at most {MAX_LINES})")
    graph = {}
    for relative in sorted(project_files(root)):
        folder = core_folder(relative)
        edges = graph.setdefault(relative, [])
        with open(os.path.join(root, relative), encoding="utf-8") as handle:
            lines = handle.readlines()
        for number, line in enumerate(lines, 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            kind, name = match.groups()
            where = f"{relative}:{number}"
            if kind == '"':
                for prefix, forbidden in SERVICE_RULES:
                    if relative.startswith(prefix) and name.startswith(forbidden):
                        problems.append(f"{where}: {prefix} may not include {name}")
                if (relative.startswith("services/cli/") and name.startswith("coordinator/") and
                        name not in CLI_MAY_INCLUDE_FROM_COORDINATOR):
                    problems.append(f"{where}: the CLI includes a coordinator internal ({name})")
                target = resolve(root, relative, name)
                if target is not None:
                    edges.append(target)
                if folder is not None and name.startswith("trajswarm/"):
                    parts = name.split("/")
                    used = parts[1] if len(parts) > 2 else None
                    if used == "dds":
                        problems.append(f"{where}: the core includes the DDS layer ({name})")
                    elif used is None or used not in ALLOWED:
                        problems.append(f"{where}: {name} is not in a core folder")
                    elif used != folder and used not in ALLOWED[folder]:
                        problems.append(f"{where}: {folder}/ may not include {used}/ ({name})")
            elif folder is not None:
                for pattern, folders in THIRD_PARTY:
                    if pattern.search(name) and folder not in folders:
                        problems.append(f"{where}: {folder}/ may not include <{name}>")
                        break
                else:
                    continue
    # Cycles: iterative depth-first search, reporting each cycle once by its smallest member.
    state = {}
    reported = set()
    for start in graph:
        if state.get(start):
            continue
        stack = [(start, iter(graph.get(start, [])))]
        path = [start]
        state[start] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
                path.pop()
                continue
            if state.get(child) == 1:
                cycle = path[path.index(child):] + [child]
                key = min(cycle)
                if key not in reported:
                    reported.add(key)
                    problems.append("include cycle: " + " -> ".join(cycle))
            elif not state.get(child):
                state[child] = 1
                path.append(child)
                stack.append((child, iter(graph.get(child, []))))
    for problem in problems:
        print(problem)
    core_files = sum(1 for f in graph if core_folder(f))
    print(f"{len(graph)} files, {core_files} in the core's folders: "
          f"{len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

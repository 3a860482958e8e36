#!/usr/bin/python3
"""Cluttered variants of deploy/scenarios/two_obstacles.yaml for the cost's growth figures
(issue 18, docs/benchmarks.md). Not part of the test suite: written to a folder of their own.

  two_obstacles_far198.yaml   the pillar and the crate plus 198 small spheres (radius 0.05 m) 2-3 m
                              from the base, out of every link's reach
  clutter_N.yaml              N obstacles, half within reach: the pillar and the crate, N/2 - 2
                              small spheres behind the robot (x < 0, within the arm's reach, away
                              from the task) and N/2 out of reach as above; clutter_2 is
                              two_obstacles itself

Usage: tests/bench/make_clutter_scenarios.py [OUT_DIR] (default /tmp/trajswarm-clutter); seeded,
so the files are the same on every run.
"""
import math
import os
import random
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "deploy", "scenarios")


def base_text():
    with open(os.path.join(SCENARIOS, "two_obstacles.yaml")) as f:
        text = f.read()
    # Robot paths are relative to the scenario file: make them absolute.
    robots = os.path.join(ROOT, "deploy", "robots")
    return text.replace("../robots", robots)


def far_sphere(rng, index):
    # Horizontal distance 2.0-2.8 m, height 0.1-1.1 m: 2-3 m from the base, and more than 1.9 m
    # from the shoulder's axis point, beyond the arm's reach (about 1.77 m with the last sphere).
    r = rng.uniform(2.0, 2.8)
    a = rng.uniform(0, 2 * math.pi)
    return ("far_%d" % index, r * math.cos(a), r * math.sin(a), rng.uniform(0.1, 1.1), 0.05)


def near_sphere(rng, index):
    # Behind the robot, within reach of its links, away from the pick-transfer-place task.
    return ("near_%d" % index, rng.uniform(-1.3, -0.6), rng.uniform(-1.0, 1.0),
            rng.uniform(0.2, 1.4), rng.uniform(0.02, 0.05))


def write(path, name, spheres):
    text = base_text().replace("name: two_obstacles", "name: " + name, 1)
    lines = [text.rstrip("\n")]
    for label, x, y, z, radius in spheres:
        lines.append("  - name: %s\n    shape: sphere\n    position: [%.6f, %.6f, %.6f]\n"
                     "    radius: %.4f" % (label, x, y, z, radius))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "/tmp/trajswarm-clutter"
    os.makedirs(out, exist_ok=True)
    rng = random.Random(18)
    write(os.path.join(out, "two_obstacles_far198.yaml"), "two_obstacles_far198",
          [far_sphere(rng, i) for i in range(198)])
    for n in (2, 20, 200, 2000):
        rng = random.Random(n)
        near = max(0, n // 2 - 2)
        far = n // 2 if n > 2 else 0
        spheres = [near_sphere(rng, i) for i in range(near)] + [far_sphere(rng, i)
                                                                 for i in range(far)]
        write(os.path.join(out, "clutter_%d.yaml" % n), "clutter_%d" % n, spheres)
    print("wrote the cluttered scenarios to " + out, file=sys.stderr)


if __name__ == "__main__":
    main()

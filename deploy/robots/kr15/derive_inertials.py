#!/usr/bin/python3
"""Derives the <inertial> blocks of kr15.urdf from its collision spheres and an assumed total
mass (see docs/robot.md, "Mass properties"). Each link is modelled as its collision spheres filled
with one uniform density, chosen so that all links together (base included) weigh TOTAL_MASS_KG:
a link's mass is proportional to its spheres' volume, its centre of mass is their volume-weighted
centroid, its inertia the spheres' solid-sphere inertias (2/5 m r^2) moved to that centroid
(parallel axes). Overlaps are ignored. Fixed child links (tool0) are kept as their own inertials.

Usage: derive_inertials.py [URDF] [--total-mass KG]   prints one <inertial> line per link.
"""

import argparse
import math
import os
import sys
import xml.etree.ElementTree as ElementTree

# Assumed: no KUKA data sheet for the KR 15/2 was available; see docs/robot.md.
TOTAL_MASS_KG = 235.0


def spheres(link):
    out = []
    for collision in link.findall("collision"):
        sphere = collision.find("geometry/sphere")
        if sphere is None:
            continue
        origin = collision.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0").split() if origin is not None
                                  else "0 0 0".split())]
        out.append((xyz, float(sphere.get("radius"))))
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("urdf", nargs="?",
                        default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "kr15.urdf"))
    parser.add_argument("--total-mass", type=float, default=TOTAL_MASS_KG)
    args = parser.parse_args()
    robot = ElementTree.parse(args.urdf).getroot()
    links = [(link.get("name"), spheres(link)) for link in robot.findall("link")]
    volume = sum(4.0 / 3.0 * math.pi * r ** 3 for _, ss in links for _, r in ss)
    density = args.total_mass / volume
    print(f"<!-- density {density:.2f} kg/m^3 from total {args.total_mass} kg -->")
    for name, ss in links:
        masses = [density * 4.0 / 3.0 * math.pi * r ** 3 for _, r in ss]
        m = sum(masses)
        if m == 0:
            continue
        c = [sum(mk * p[k] for mk, (p, _) in zip(masses, ss)) / m for k in range(3)]
        inertia = [[0.0] * 3 for _ in range(3)]
        for mk, (p, r) in zip(masses, ss):
            d = [p[k] - c[k] for k in range(3)]
            dd = sum(v * v for v in d)
            for a in range(3):
                for b in range(3):
                    inertia[a][b] += mk * ((dd if a == b else 0.0) - d[a] * d[b])
                inertia[a][a] += 0.4 * mk * r * r
        print(f'{name}: <inertial><origin xyz="{c[0]:.4f} {c[1]:.4f} {c[2]:.4f}" rpy="0 0 0"/>'
              f'<mass value="{m:.3f}"/><inertia ixx="{inertia[0][0]:.4f}" ixy="{inertia[0][1]:.4f}" '
              f'ixz="{inertia[0][2]:.4f}" iyy="{inertia[1][1]:.4f}" iyz="{inertia[1][2]:.4f}" '
              f'izz="{inertia[2][2]:.4f}"/></inertial>')
    return 0


if __name__ == "__main__":
    sys.exit(main())

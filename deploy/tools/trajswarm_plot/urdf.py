"""The serial chain of a URDF, read the same way for the joint limits and for the arm's geometry."""

import xml.etree.ElementTree as ElementTree

import numpy as np

from .geometry import rpy_matrix
from .inputs import PlotInputError


def read_chain(urdf_path, base_link, tip_link):
    """(the URDF's root element, the <joint> elements from base_link to tip_link in chain order)."""
    try:
        root = ElementTree.parse(urdf_path).getroot()
    except (OSError, ElementTree.ParseError) as error:
        raise PlotInputError(f"URDF '{urdf_path}': {error}") from None
    by_child = {}
    for joint in root.iter("joint"):
        child = joint.find("child")
        if child is not None:
            by_child[child.get("link")] = joint
    chain = []
    link = tip_link
    while link != base_link:
        joint = by_child.get(link)
        if joint is None:
            raise PlotInputError(f"URDF '{urdf_path}': no chain from '{base_link}' to '{tip_link}'")
        chain.append(joint)
        link = joint.find("parent").get("link")
    chain.reverse()
    return root, chain


def origin_of(element):
    """(rotation, translation) of a URDF <origin> child of element (identity when absent)."""
    origin = element.find("origin") if element is not None else None
    xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
    rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    return rpy_matrix(*rpy), np.array(xyz, float)

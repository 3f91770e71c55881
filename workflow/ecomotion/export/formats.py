"""Which robot program formats a robot gets: ROS 2 every robot, URScript the UR joints, RAPID the IRB 6640.

Light (numpy and the formats' conventions only), so that the Snakemake process decides it from a prepared
station without loading a robot library.
"""

from __future__ import annotations

from . import rapid, urscript

#: every format, in the order the jobs write them
FORMATS = ("rapid", "urscript", "ros2")
#: the formats' names in words
NAMES = {"rapid": "RAPID", "urscript": "URScript", "ros2": "ROS 2"}


def formats_for(model: str | None, joint_names) -> list[str]:
    """The formats of a robot, in :data:`FORMATS` order: RAPID for the built-in ``irb6640`` (some joints
    perhaps locked), URScript for a robot whose joints are the UR ones, ROS 2 for every robot."""
    out = []
    if rapid.supports(model, joint_names):
        out.append("rapid")
    if urscript.supports(joint_names):
        out.append("urscript")
    return out + ["ros2"]

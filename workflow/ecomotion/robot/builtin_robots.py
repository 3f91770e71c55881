"""The built-in robots: their URDFs, flange frames, motor data and default self pairs.

The IRB 6640 is in ``robots/``; the UR10 and the xArm 7 are read as the installed example-robot-data
package ships them."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
ROBOTS_DIR = PACKAGE_DIR / "robots"



def example_robot_data() -> Path:
    """The robot descriptions of the installed ``example-robot-data`` package (PyPI), as shipped."""
    from importlib import metadata  # here: importing it costs every job 15 ms

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        return Path("example-robot-data is not installed")
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


# Built-in robots: URDF, flange frame, and the link pairs checked for self collision when a station
# does not derive them (robot.self_collision.derive: false).
BUILTIN_ROBOTS = {
    "irb6640": {
        "urdf": ROBOTS_DIR / "irb6640" / "irb6640.urdf",
        "flange": "tool0",
        "motors": ROBOTS_DIR / "irb6640" / "motors.yaml",  # electrical energy model defaults (estimates)
        # From the robot's README (sampled over the joint ranges), plus the tool against the arm.
        "self_collision_pairs": [
            ["base_link", "link_3"], ["base_link", "link_4"], ["base_link", "link_5"], ["base_link", "link_6"],
            ["link_1", "link_3"], ["link_1", "link_4"], ["link_1", "link_5"], ["link_1", "link_6"],
            ["link_2", "link_4"], ["link_2", "link_5"], ["link_2", "link_6"],
            ["base_link", "tool"], ["link_1", "tool"], ["link_2", "tool"], ["link_3", "tool"],
        ],
    },
    # Universal Robots UR10 and UFACTORY xArm 7 exactly as example-robot-data ships them (package://
    # mesh URIs, collision meshes); see robots/README.md.
    "ur10": {"urdf": lambda: example_robot_data() / "ur_description" / "urdf" / "ur10_robot.urdf",
             "flange": "tool0", "motors": None, "self_collision_pairs": None},
    "xarm7": {"urdf": lambda: example_robot_data() / "xarm_description" / "urdf" / "xarm7.urdf",
              "flange": "link_eef", "motors": None, "self_collision_pairs": None},
}

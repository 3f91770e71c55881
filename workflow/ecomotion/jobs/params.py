"""The params of every job, from the prepared station: each job's whole definition.

A job gets as params everything its result depends on besides its input files: a segment job its two
end configurations, the digest of what it reads of the robot, tool and cell (planning: the kinematics
and collision geometry alone, :func:`ecomotion.station.prepared.planning_digest`; the later steps: the
whole geometry with the dynamics), the settings it uses; a job over the whole station its part of the
prepared record (:func:`station_part`). It reads the robot and the cell from the content-addressed cell
record of its digest, which the Snakemake process writes when it reads the workflow; no job has the
prepared station as an input. So an edit reruns exactly the jobs whose definition it changes, in one
run (docs/workflow.md, "What is tracked"). The values are plain JSON (Snakemake stores and compares them).
"""

from __future__ import annotations

from ..station.cycle import Segment
from ..station.prepared import PreparedStation
from .layout import CACHE_DIR


def _q(q) -> list[float]:
    return [round(float(x), 12) for x in q]  # IK results agree to ~1e-15 (polished): stable params


def plan_params(p: PreparedStation, sg: Segment) -> dict:
    """A segment's definition for planning: end configurations, the planning digest, clearance, planner settings."""
    return {"index": sg.index, "q_start": _q(sg.q_start), "q_end": _q(sg.q_end), "planning": p.planning_digest,
            "clearance_m": float(p.settings["clearance_m"]), "planner": dict(p.settings["planner"])}


def dynamics_params(p: PreparedStation) -> dict:
    """What every job that computes or measures a motion's dynamics takes of the settings: the objective,
    the drive model as applied and the torque-rate limit."""
    s = p.settings
    return {"objective": s.get("objective", "paper"), "drives": dict(s.get("drives", {})),
            "torque_rate": dict(s.get("torque_rate") or {"enabled": False})}


def timing_params(p: PreparedStation, sg: Segment, c_e: float) -> dict:
    """Velocity tuning of a planned segment at one weight (the path itself is the job's input);
    ``c_e`` is the weight of the station's objective (c_e, or c_el for the electrical one)."""
    return {"geometry": p.geometry_digest, "segment": sg.index, "c_e": float(c_e), "N": int(p.settings["N"]),
            "clearance_m": float(p.settings["clearance_m"]), **dynamics_params(p)}


def pair_params(p: PreparedStation, origin: str, target: str) -> dict:
    """A weld pair's whole definition (sequence.order optimise): its ends as a segment would have them,
    planning as plan_params, tuning at the sequence's weight as timing_params."""
    ends = dict(zip(("home", *p.weld_names), (p.home, *p.segment_ends())))
    sg = Segment(0, origin, target, ends[origin], ends[target])
    plan = plan_params(p, sg)
    plan.pop("index")
    timing = timing_params(p, sg, p.sequence["weight"])
    timing.pop("segment")
    return {"origin": origin, "target": target, **plan, **timing, "weight": timing.pop("c_e")}


def station_part(p: PreparedStation) -> dict:
    """What a job over the whole station reads of it (:func:`ecomotion.station.build.load_station_part`):
    the geometry digest, home and the welds as solved (their approach points and contacts), the tool's
    tips and the settings the moves, figures and exports use (not the process times: a job that needs
    them, the coordination of a cell, adds them as ``process``)."""
    s = p.settings
    return {"geometry": p.geometry_digest, "name": p.name, "file": p.file, "home": _q(p.home),
            "weld_names": list(p.weld_names), "welds": [_q(q) for q in p.welds],
            "approaches": [{"distance_m": float(a["distance_m"]), "q": _q(a["q"]),
                            "T_weld": [[round(float(x), 12) for x in row] for row in a["T_weld"]],
                            "touched": list(a["touched"])} for a in p.approaches],
            "tips": list(p.tips),
            "settings": {"N": int(s["N"]), "clearance_m": float(s["clearance_m"]),
                         "approach_m": float(s.get("approach_m", 0.0)), "sequence": dict(p.sequence),
                         **dynamics_params(p)}}


def visual_meshes(p: PreparedStation) -> list[list[str]]:
    """(URI, sha256) of every mesh file the robot's URDF visuals read (:mod:`ecomotion.robot.visuals`): what the
    playback draws besides the robot's record, so that a changed visual mesh reruns it."""
    from ..robot.robot import robot_urdf
    from ..robot.visuals import visual_mesh_files

    d = p.definition
    urdf, packages = robot_urdf(d.get("_file", "(station)"), d["robot"])
    return [list(x) for x in visual_mesh_files(str(urdf), packages)]


def approach_params(p: PreparedStation) -> dict:
    """The approach/depart moves' whole definition: the station's part (every weld's two ends, the settings)."""
    return station_part(p)


_OCP_SETTINGS: dict | None = None


def ocp_settings() -> dict:
    """The optimisation's default settings (ecomotion.ocp.OcpSettings) as params; read once."""
    global _OCP_SETTINGS
    if _OCP_SETTINGS is None:
        from dataclasses import asdict

        from ..ocp import OcpSettings

        _OCP_SETTINGS = asdict(OcpSettings())
    return dict(_OCP_SETTINGS)


#: the regularisation weights of step (iii) that settings.optimization.regularize: false sets to zero
REGULARIZATION_WEIGHTS = ("regularization", "velocity_regularization", "acceleration_regularization",
                          "travel_regularization")


def optimization_settings(p: PreparedStation) -> dict:
    """Step (iii)'s settings: the built-in ones (OcpSettings) with the station's settings.optimization over them."""
    return settings_of(p.settings.get("optimization"))


def settings_of(optimization: dict | None) -> dict:
    """Step (iii)'s settings (OcpSettings' fields) of a station's settings.optimization (None: the built-in ones)."""
    out = ocp_settings()
    opt = dict(optimization or {})
    if not opt.pop("regularize", True):
        out |= {k: 0.0 for k in REGULARIZATION_WEIGHTS}
    return out | opt


def ocp_params(p: PreparedStation, sg: Segment, c_e: float) -> dict:
    """Optimisation of a velocity-tuned segment at one weight, with the solver cache and the settings."""
    return {**timing_params(p, sg, c_e), "cache_dir": CACHE_DIR, "settings": optimization_settings(p)}


def takt_point_params(p: PreparedStation, sg: Segment, point: dict) -> dict:
    """A time-constrained solve of a segment (issue 30): step (iii)'s definition as ocp_params has it, without
    a weight, and the point (its bound, price, start and neighbours, ecomotion.report.takt_points)."""
    out = ocp_params(p, sg, point["start_c_e"])
    out.pop("c_e")
    return out | {"point": dict(point)}


def track_params(p: PreparedStation, c_e: float) -> dict:
    """Tracking of a station's optimised motions at one weight: the geometry and the dynamics they were
    planned with, the payload (the station file's tool: the perturbations change it) and settings.tracking."""
    tool = p.definition["tool"]
    return {"geometry": p.geometry_digest, "c_e": float(c_e), "clearance_m": float(p.settings["clearance_m"]),
            "segments": [sg.index for sg in p.segments()], **dynamics_params(p),
            "payload": {"mass_kg": float(tool["mass_kg"]), "com": [float(c) for c in tool["com"]],
                        "inertia_kgm2": [float(v) for v in tool["inertia_kgm2"]]},
            "tracking": dict(p.settings.get("tracking") or {})}


def prepare_params(p: PreparedStation) -> dict:
    """What the prepared record depends on: the station file, the scenario's overrides, the content key
    and the digests of the other files it read (a changed URDF or mesh prepares it again)."""
    out = {"file": p.file, "overrides": p.overrides, "key": p.key, "files": dict(sorted(p.files.items()))}
    return out if p.robot is None else {**out, "robot": p.robot}  # one robot of a station with several


SEGMENT_PARAMS = {"plan_path": ("segment", lambda p, sg, ce: plan_params(p, sg)),
                  "tune_velocity": ("timing", timing_params),
                  "solve_ocp": ("ocp", ocp_params)}


def segment_params(rule: str, p: PreparedStation, sg: Segment, c_e: float | None) -> dict:
    """``{name: value}`` of a per-segment rule's params (the rules and standalone runs both use this)."""
    name, make = SEGMENT_PARAMS[rule]
    return {name: make(p, sg, c_e)}

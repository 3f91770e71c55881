# Shared parse-time work: validate the config, load and check every station, list segments.
# No algorithms here: everything is in the ecomotion package.
import os
import sys
from pathlib import Path

from snakemake.utils import validate

from ecomotion.errors import EcomotionError
from ecomotion import jobs
from ecomotion.station import load_station, segments

validate(config, "../schemas/config.schema.yaml", set_default=True)


wildcard_constraints:
    station=r"[A-Za-z0-9_]+",
    scenario=r"[A-Za-z0-9_]+",
    segment=r"seg\d\d",
    ce=r"[0-9.e+-]+",

RES = jobs.RES
PATHS = jobs.PATHS


def _load(name, scenario):
    if scenario not in config["scenarios"]:
        sys.exit(f"ecomotion: config: run_scenarios: unknown scenario '{scenario}'")
    path = jobs.station_path(config["stations_dir"], name)
    try:
        return load_station(path, config["scenarios"][scenario])
    except EcomotionError as e:
        sys.exit(f"ecomotion: bad station: {' '.join(str(e).split())}")
    except Exception as e:  # a bug rather than a bad file: still one line that names the file
        if os.environ.get("ECOMOTION_TRACEBACK"):
            raise
        sys.exit(f"ecomotion: internal error while loading {path}: {type(e).__name__}: {' '.join(str(e).split())[:300]} "
                 "(please report it with the station file; ECOMOTION_TRACEBACK=1 shows the traceback)")


STATIONS = {(s, sc): _load(s, sc) for s in config["stations"] for sc in config["run_scenarios"]}
SEGMENTS = {key: segments(st) for key, st in STATIONS.items()}


def station_of(wc):
    return STATIONS[(wc.station, wc.scenario)]


def segment_of(wc):
    return SEGMENTS[(wc.station, wc.scenario)][int(wc.segment[3:])]


def plan_params(wc):
    return jobs.plan_params(station_of(wc), segment_of(wc))


def timing_params(wc):
    return jobs.timing_params(station_of(wc), segment_of(wc), float(wc.ce))


def ocp_params(wc):
    return jobs.ocp_params(station_of(wc), segment_of(wc), float(wc.ce))


def segment_ids(station, scenario):
    return [sg.id for sg in SEGMENTS[(station, scenario)]]


def per_segment(template, station, scenario):
    return expand(template, station=station, scenario=scenario, segment=segment_ids(station, scenario))


def per_segment_ce(template, station, scenario):
    st = STATIONS[(station, scenario)]
    return expand(template, station=station, scenario=scenario, segment=segment_ids(station, scenario),
                  ce=[jobs.ce_label(c) for c in st.settings.weights])


def print_comparisons():
    """The Table II comparison of every station and scenario, printed at the end of a run."""
    for st, sc in STATIONS:
        f = Path(PATHS["report_station"]["comparison"].format(station=st, scenario=sc))
        if f.exists():
            print()
            print(f.read_text())

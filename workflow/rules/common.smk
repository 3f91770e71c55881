# Shared parse-time work: validate the config, get every station's prepared record (checked once,
# then read from a content-addressed cache), list the segments, give each job its params.
# No algorithms here: everything is in the ecomotion package.
import os
import sys
from pathlib import Path

from snakemake.utils import validate

from ecomotion.errors import EcomotionError
from ecomotion.messages import did_you_mean
from ecomotion.jobs.config import config_problem, station_problem
from ecomotion.jobs import layout
from ecomotion.jobs.bytecode import write_bytecode
from ecomotion.jobs.code import code_store, track_library_code
from ecomotion.jobs.run import command as run_script, python_first_on_path, run_params
from ecomotion.jobs import params as job_params
from ecomotion.station.line import line_path, load_line
from ecomotion.station.schema import station_path
from ecomotion.station.cell import cell_robot_names, station_name as cell_station
from ecomotion.station.prepared import CheckFailed, prepared_stations, station_file
from ecomotion.sequencing.settings import NAME_PATTERN, pairs as sequence_pairs
from ecomotion.sequencing.record import ordered_segment, read_order

def _check_config():
    """A bad config key or station name ends the run here with one line (ecomotion.jobs.config)."""
    problem = config_problem(config) or station_problem(config)
    if problem:
        sys.exit(f"ecomotion: config: {problem}")


# The order among ready jobs (the greedy scheduler takes the highest priority first, then the largest
# inputs): the small jobs on the way to a long one first (the collections, the station tables and the takt
# allocation that program_takt waits for), then the long single jobs, longest first (30-45 s each at
# stud_welding: the programs, the tracking, the approach moves; 10-20 s: the segment figures), so that these
# start as soon as they can and run side by side, not alone at the end after the short ones
# (docs/performance.md, "The run's last minute").
PRIORITY_CHAIN = 100
PRIORITY_LONG = 50
PRIORITY_MEDIUM = 20


_check_config()
validate(config, "../schemas/config.schema.yaml", set_default=True)
# Every job imports the package: its bytecode is written here, once, not compiled by each job
# (PYTHONDONTWRITEBYTECODE keeps Python from writing it; README, "Overhead").
write_bytecode()


def _list_changes_params_fix():
    """Snakemake 9.27 prints, under ``--list-changes params``, the last output of every job with recorded
    params, changed or not: ``ParamsChange.__or__`` returns its right side (with its file) when the left is
    empty, and a change is iterated over its files even when it is empty. Only ``--list-changes`` iterates
    a change (the rerun decision uses its truth value), so an empty change iterates over nothing here.
    Applied only where the bug is there."""
    from snakemake.persistence import ParamsChange

    if list(ParamsChange(files={"probe"})):
        ParamsChange.__iter__ = lambda self: iter(self.files if self else ())


_list_changes_params_fix()


def _rate_limit_timer_fix():
    """Snakemake 9.27's job scheduler ends every scheduling round by starting a ``threading.Timer`` of the
    rate limit's timespan (5 s: profiles/default) that wakes its loop again. The timer is not a daemon
    thread, so the process waits for the last one before it exits: up to 5 s after every run that executed
    jobs, and twice in each SLURM job (its Snakemake and the one srun starts there). A daemon timer wakes the
    loop the same way while the run lasts and does not hold the exit (docs/performance.md, "Overhead").
    Applied only where the method is there."""
    import threading
    from snakemake.scheduling.job_scheduler import JobScheduler

    if not callable(getattr(JobScheduler, "_schedule_reevalutation", None)):
        return

    def _schedule_reevalutation(self, delay):
        timer = threading.Timer(delay, lambda: self._open_jobs.release())
        timer.daemon = True
        timer.start()

    JobScheduler._schedule_reevalutation = _schedule_reevalutation


_rate_limit_timer_fix()


wildcard_constraints:
    station=r"[A-Za-z0-9_]+(?:\.[A-Za-z0-9_]+)?",
    cell=r"[A-Za-z0-9_]+",
    line=r"[A-Za-z0-9_]+",
    scenario=r"[A-Za-z0-9_]+",
    segment=r"seg\d\d",
    ce=r"[0-9.e+-]+",
    origin=NAME_PATTERN,
    target=NAME_PATTERN,
    scenario_a=r"[A-Za-z0-9_]+",
    scenario_b=r"[A-Za-z0-9_]+",
    tb=r"\d+\.\d{3}",


PATHS = layout.PATHS


python_first_on_path()  # the python of run_script's commands is this process's (ecomotion.jobs.run)


def _lines():
    """Every line of the run, checked; a bad line file ends the run here, before any job, with one line."""
    try:
        return {name: load_line(line_path(config["lines_dir"], name), config["stations_dir"], config["scenarios"])
                for name in config["lines"]}
    except EcomotionError as e:
        sys.exit(f"ecomotion: bad line: {' '.join(str(e).split())}")


LINES = _lines()


def _cells():
    """{station: [its robots]} of every station of the run with several robots (ecomotion.station.cell)."""
    out = {}
    try:
        for name in config["stations"]:
            robots = cell_robot_names(station_file(station_path(config["stations_dir"], name)))
            if robots:
                out[name] = robots
    except EcomotionError as e:
        sys.exit(f"ecomotion: bad station: {' '.join(str(e).split())}")
    return out


CELL_ROBOTS = _cells()


def _robot_stations(names):
    """The run's stations, each robot of a station with several as its own station <station>.<robot>."""
    out = []
    for n in names:
        out += [cell_station(n, r) for r in CELL_ROBOTS[n]] if n in CELL_ROBOTS else [n]
    return out


def _compared():
    """(station, a, b) of every comparison of config ``compare``; a station with several robots is compared
    robot by robot. An unknown scenario or station ends the run here with one line."""
    out = []
    for i, c in enumerate(config["compare"]):
        for key in ("a", "b"):
            if c[key] not in config["scenarios"]:
                hint = did_you_mean(c[key], config["scenarios"], "the config's scenarios")
                sys.exit(f"ecomotion: config: compare[{i}].{key}: unknown scenario '{c[key]}' ({hint})")
        try:
            robots = [] if layout.station_robot(c["station"]) else \
                cell_robot_names(station_file(station_path(config["stations_dir"], c["station"])))
        except EcomotionError as e:
            sys.exit(f"ecomotion: config: compare[{i}].station: {' '.join(str(e).split())}")
        out += [(s, c["a"], c["b"]) for s in ([cell_station(c["station"], r) for r in robots] or [c["station"]])]
    return list(dict.fromkeys(out))


COMPARE = _compared()


def _prepared():
    """Every (station, scenario) of the run and of its lines, checked (or found in the cache); a bad one
    ends the run here, before any job, with one line."""
    unknown = [sc for sc in config["run_scenarios"] if sc not in config["scenarios"]]
    if unknown:
        sys.exit(f"ecomotion: config: run_scenarios: unknown scenario '{unknown[0]}'")
    keys = [(name, sc) for name in _robot_stations(config["stations"]) for sc in config["run_scenarios"]]
    keys += [k for ln in LINES.values() for k in ((s.station, s.scenario) for s in ln.stations) if k not in keys]
    keys += [k for s, a, b in COMPARE for k in ((s, a), (s, b)) if k not in keys]  # compared: both join the run
    rf = RATE_FIGURE
    if rf and (rf["station"], rf["scenario"]) in keys:
        if rf["without"] not in config["scenarios"]:
            sys.exit(f"ecomotion: config: rate_figure.without: unknown scenario '{rf['without']}'")
        keys.append((rf["station"], rf["without"]))
    pairs = [((name, sc), (station_path(config["stations_dir"], name), config["scenarios"][sc],
                           layout.station_robot(name)))
             for name, sc in dict.fromkeys(keys)]
    try:
        return prepared_stations(pairs, layout.CACHE_DIR)
    except EcomotionError as e:
        sys.exit(f"ecomotion: bad station: {' '.join(str(e).split())}")
    except CheckFailed as e:  # a bug rather than a bad file: still one line that names the file
        if os.environ.get("ECOMOTION_TRACEBACK"):
            raise e.error
        sys.exit(f"ecomotion: internal error while loading {e.path}: {type(e.error).__name__}: "
                 f"{' '.join(str(e.error).split())[:300]} "
                 "(please report it with the station file; ECOMOTION_TRACEBACK=1 shows the traceback)")


RATE_FIGURE = config.get("rate_figure")
if RATE_FIGURE and RATE_FIGURE["station"] not in config["stations"]:
    RATE_FIGURE = None  # the figure's station is not run: no figure
PREPARED = _prepared()
# (station, scenario) pairs in the config's order (a cell's robots each their own); the rate figure's scenario
# without the limit is prepared but runs only its one segment
STATIONS = [k for k in PREPARED if not (RATE_FIGURE and k == (RATE_FIGURE["station"], RATE_FIGURE["without"])
                                        and RATE_FIGURE["without"] not in config["run_scenarios"])]
# (station with several robots, scenario) -> its robots' stations <station>.<robot>
CELLS = {(c, sc): [cell_station(c, r) for r in robots] for c, robots in CELL_ROBOTS.items()
         for sc in config["run_scenarios"]}
SEGMENTS = {key: p.segments() for key, p in PREPARED.items()}


def prepared_of(wc):
    return PREPARED[(wc.station, wc.scenario)]


def segment_of(wc):
    return SEGMENTS[(wc.station, wc.scenario)][int(wc.segment[3:])]


def segment_inputs(rule):
    """A per-segment rule's inputs (ecomotion.jobs.layout): the upstream step's output, nothing of the
    station (its robot and cell come from the cell record its params name)."""
    return layout.inputs(rule)


def prepare_params(wc):
    return job_params.prepare_params(prepared_of(wc))


def sequenced(station, scenario):
    """The station's weld order is optimised (sequence.order optimise): its segments follow the order job."""
    return PREPARED[(station, scenario)].sequence["order"] == "optimise"


def order_file(wc, key="order"):
    return PATHS["order_welds"][key].format(station=wc.station, scenario=wc.scenario)


def order_inputs(wc):
    """[the weld order, its table] for the jobs that name or report the segments of a sequenced station."""
    return [order_file(wc), order_file(wc, "orders")] if sequenced(wc.station, wc.scenario) else []


def plan_params(wc):
    return job_params.plan_params(prepared_of(wc), segment_of(wc))


def tune_inputs(wc):
    """Step (ii)'s input: the segment's planned path, or for a sequenced station its pair's (order_path)."""
    templates = layout.inputs("tune_velocity", sequenced(wc.station, wc.scenario))
    return {k: v.format(**dict(wc.items())) for k, v in templates.items()}


def plan_stats(wc):
    """Every segment's planning statistics, in cycle order (a sequenced station's: its pairs', order_path)."""
    step = "order_path" if sequenced(wc.station, wc.scenario) else "plan_path"
    return per_segment(PATHS[step]["stats"], wc.station, wc.scenario)


def order_path_inputs(wc):
    """The pair job's path and statistics of a segment of the optimised order (the order is a checkpoint:
    a segment reruns when its pair changes, or the order gives it another pair)."""
    record = read_order(checkpoints.order_welds.get(station=wc.station, scenario=wc.scenario).output.order)
    origin, target = ordered_segment(record, int(wc.segment[3:]))
    return {k: PATHS["sweep_pair"][k].format(station=wc.station, scenario=wc.scenario, origin=origin, target=target)
            for k in ("path", "stats")}


def pair_params(wc):
    return job_params.pair_params(prepared_of(wc), wc.origin, wc.target)


def pair_files(wc):
    """Every pair job's cost row of a sequenced station (the pairs an admissible order can use)."""
    p = prepared_of(wc)
    return [PATHS["sweep_pair"]["pair"].format(station=wc.station, scenario=wc.scenario, origin=a, target=b)
            for a, b in sequence_pairs(p.sequence, p.weld_names)]


def timing_params(wc):
    return job_params.timing_params(prepared_of(wc), segment_of(wc), float(wc.ce))


def ocp_params(wc):
    return job_params.ocp_params(prepared_of(wc), segment_of(wc), float(wc.ce))


def segment_ids(station, scenario):
    return [sg.id for sg in SEGMENTS[(station, scenario)]]


def ce_labels(station, scenario):
    return [layout.ce_label(c) for c in PREPARED[(station, scenario)].weights]


def per_segment(template, station, scenario):
    return expand(template, station=station, scenario=scenario, segment=segment_ids(station, scenario))


def per_segment_ce(template, station, scenario):
    return expand(template, station=station, scenario=scenario, segment=segment_ids(station, scenario),
                  ce=ce_labels(station, scenario))


def print_comparisons():
    """The Table II comparison of every station and scenario, printed at the end of a run."""
    for station, scenario in STATIONS:
        f = Path(PATHS["report_station"]["comparison"].format(station=station, scenario=scenario))
        if f.exists():
            print()
            print(f.read_text())

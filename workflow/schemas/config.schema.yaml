$schema: "https://json-schema.org/draft/2020-12/schema"
title: ecomotion workflow configuration
type: object
additionalProperties: false
properties:
  stations_dir:
    type: string
    description: Folder holding the station definitions.
    default: stations
  stations:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    minItems: 1
    description: Stations to run, each a folder with station.yaml or a file <name>.yaml in stations_dir.
    default: [stud_welding]
  scenarios:
    type: object
    description: >-
      Named overrides of the stations' settings block (same keys as a station's settings,
      see station.schema.yaml); results of scenario <name> go to results/<station>/<name>/.
      No defaults here: a key left out keeps the station file's value.
    propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        N: {type: integer, minimum: 2, description: "Intervals per phase."}
        clearance_m: {type: number, minimum: 0, description: "Clearance d_c [m]."}
        approach_mm: {type: number, minimum: 0, description: "Approach and depart distance at the welds [mm]."}
        allow_zero_approach: {type: boolean, description: "Allow approach_mm 0."}
        energy_weights:
          type: array
          items: {type: number, minimum: 0}
          minItems: 1
          description: The energy weights c_e to sweep.
        objective: {enum: [paper, electrical], description: "What steps (ii) and (iii) minimise."}
        electrical_weights:
          type: array
          items: {type: number, minimum: 0}
          minItems: 1
          description: The weights c_el [s/J] to sweep with objective electrical.
        drives:
          type: object
          description: The drive model, merged key by key into the station's.
          additionalProperties: false
          properties:
            rotor_inertia: {enum: [true, false, auto]}
            friction: {enum: [true, false, auto]}
            braking_recovery: {type: boolean}
        torque_rate:
          type: object
          description: The torque-rate limit, merged key by key into the station's.
          additionalProperties: false
          properties:
            enabled: {type: boolean}
            ramp_time_s: {type: number, exclusiveMinimum: 0}
            limits: {type: array, items: {type: number, exclusiveMinimum: 0}}
        optimization:
          type: object
          description: Settings of step (iii), merged key by key into the station's.
          additionalProperties: false
          properties:
            regularize: {type: boolean}
            wrist_turns: {type: boolean}
            max_iterations: {type: integer, minimum: 1}
            rel_tol: {type: number, exclusiveMinimum: 0}
            method: {enum: [ipopt, fatrop]}
        process:
          type: object
          description: Process, fixed and takt times, merged key by key into the station's.
          additionalProperties: false
          properties:
            weld_time_s: {type: number, minimum: 0}
            fixed_time_s: {type: number, minimum: 0}
            takt_s: {type: [number, "null"], exclusiveMinimum: 0}
        sequence:
          type: object
          description: The weld order (given or optimise), merged key by key into the station's.
          additionalProperties: false
          properties:
            order: {enum: [given, optimise]}
            tour: {enum: [closed, open]}
            weight: {type: number, minimum: 0}
            time_limit_s: {type: number, exclusiveMinimum: 0}
            solution_limit: {type: integer, minimum: 1}
            seed: {type: integer, minimum: 0}
            precedence: {type: array, items: {type: array, items: {type: string}, minItems: 2, maxItems: 2}}
            first: {type: [string, "null"]}
            last: {type: [string, "null"]}
        plant:
          type: object
          description: What the plant pays, merged key by key into the station's.
          additionalProperties: false
          properties:
            cycles_per_year: {type: number, exclusiveMinimum: 0}
            price_per_kwh: {type: number, minimum: 0}
            currency: {type: string}
            co2_kg_per_kwh: {type: number, minimum: 0}
        planner:
          type: object
          description: Planner settings, merged key by key into the station's.
          additionalProperties: false
          properties:
            algorithm: {enum: [RRTConnect, RRT, PRM, BITstar]}
            time_limit_s: {type: number, exclusiveMinimum: 0}
            seed: {type: integer}
            range_rad: {type: number, minimum: 0}
            simplify: {type: boolean}
    default: {base: {}}
  run_scenarios:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    minItems: 1
    description: Which scenarios to run.
    default: [base]
  lines_dir:
    type: string
    description: Folder holding the line definitions (lines/<name>.yaml, workflow/schemas/line.schema.yaml).
    default: lines
  lines:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
    description: >-
      Lines to run: each line's stations (at the scenario each names) join the run's stations, and
      results/lines/<name>/ gets the line table, its text and the takt figure.
    default: []
  rate_figure:
    type: [object, "null"]
    description: >-
      The figure of one segment's optimised torques with and without the torque-rate limit
      (results/<station>/<scenario>/report/figures/rate_limit.png, in the review report): the segment at the
      weight, in the scenario and in a scenario without the limit (only that segment's jobs run in it).
      null: no such figure.
    additionalProperties: false
    required: [station, segment, ce]
    properties:
      station: {type: string, pattern: "^[A-Za-z0-9_]+$"}
      scenario: {type: string, default: base}
      without: {type: string, default: no_rate, description: "A scenario of the same station without the limit."}
      segment: {type: string, pattern: "^seg[0-9][0-9]$"}
      ce: {type: number, minimum: 0}
    default: {station: stud_welding, scenario: base, without: no_rate, segment: seg07, ce: 1.0e-8}
  program:
    type: object
    description: >-
      The robot programs of every station and weight (job export_program, docs/programs.md):
      ROS 2 for every robot, URScript for a robot with the UR joints, RAPID for the built-in IRB 6640;
      each written, read back, replayed by its controller model and checked against the planned cycle.
    additionalProperties: false
    default: {}
    properties:
      ros2:
        type: object
        additionalProperties: false
        default: {}
        properties:
          rate_hz: {type: number, exclusiveMinimum: 0, maximum: 10000, default: 500.0, description: "Points of the JointTrajectory per second (every piece's start and end besides) [Hz]."}
          tolerance_rad: {type: number, exclusiveMinimum: 0, default: 1.0e-4, description: "Largest joint deviation of the controller's quintic replay from the plan [rad]."}
      urscript:
        type: object
        additionalProperties: false
        default: {}
        properties:
          period_s: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.002, description: "The controller period, one servoj setpoint each: e-Series 0.002 s, CB series 0.008 s."}
          lookahead_time_s: {type: number, minimum: 0.03, maximum: 0.2, default: 0.03, description: "servoj's lookahead_time [s] (URScript's range 0.03 to 0.2)."}
          gain: {type: number, minimum: 100, maximum: 2000, default: 2000, description: "servoj's gain (URScript's range 100 to 2000)."}
          tolerance_rad: {type: number, exclusiveMinimum: 0, default: 1.0e-4, description: "Largest joint deviation of the setpoints from the plan [rad]."}
      rapid:
        type: object
        additionalProperties: false
        default: {}
        properties:
          min_move_s: {type: number, exclusiveMinimum: 0, default: 0.02, description: "Shortest MoveAbsJ move the targets may be spaced at [s]; a piece that needs shorter moves is refused."}
          max_move_s: {type: number, exclusiveMinimum: 0, default: 0.2, description: "Longest MoveAbsJ move (the spacing tried first) [s]."}
          max_stretch: {type: number, minimum: 1, default: 1.5, description: "Largest factor by which the MoveAbsJ \\T of a piece may be slowed so that its replay holds the velocity, torque and torque-rate limits; beyond it the piece is refused."}
  compare:
    type: array
    description: >-
      Scenarios compared side by side: each entry's station runs in both scenarios (they join the run),
      and results/comparisons/<station>/<a>-vs-<b>/ gets comparison.parquet (per segment and for the
      cycle: time, energy, clearance, status), inputs.parquet (what differs in the inputs) and
      comparison.html. A station with several robots is compared robot by robot (<station>.<robot>).
    items:
      type: object
      additionalProperties: false
      required: [station, a, b]
      properties:
        station: {type: string, pattern: "^[A-Za-z0-9_]+(\\.[A-Za-z0-9_]+)?$"}
        a: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "Scenario A (the reference)."}
        b: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "Scenario B (changes are B against A)."}
    default: []
  snakemake_report:
    type: string
    description: >-
      Where `snakemake --report` writes this run's Snakemake report (the Makefile's targets do), linked
      from the review page (review_page).
    default: results/report.html
  review_page:
    type: string
    pattern: "^results/.*[.]html$"
    description: >-
      Where the job review_run writes this run's review page (the stations, lines and cells of this
      config, opening on their cycle times; a file below results/); each overlay of a make target names
      its own, so that one run's page does not replace another's.
    default: results/review.html
  takt_targets:
    type: object
    description: >-
      Takt targets [s] per station name, for the allocation at takt (report_takt, issue 30): a station
      listed here is held to this takt instead of its settings.process.takt_s (a station with neither gets
      its fronts and no allocation). A line's stations are held to the line's takt in the line table.
    propertyNames: {pattern: "^[A-Za-z0-9_.]+$"}
    additionalProperties: {type: number, exclusiveMinimum: 0}
    default: {}
  takt_refine:
    type: object
    description: >-
      Time-constrained solves where a station's time-energy fronts are too coarse (issue 30, docs/takt.md):
      per station at most max_points gaps wider than gap_s between neighbouring front points, those next to
      the allocation at the station's takt first, each solved once more as the least electrical energy within
      the gap's midpoint (a job per point, its motion verified like every other), and with slow_end the segments
      the allocation leaves on their slowest point beyond it. Off by default (max_points 0, slow_end false).
    additionalProperties: false
    default: {}
    properties:
      gap_s:
        type: number
        minimum: 0.01
        default: 0.1
        description: "A gap in travel time between neighbouring front points wider than this is filled [s]."
      max_points:
        type: integer
        minimum: 0
        default: 0
        description: "At most this many time-constrained solves per station in the gaps (0: none)."
      slow_end:
        type: boolean
        default: false
        description: >-
          Where the allocation at a station's takt leaves slack and puts segments on their slowest front point,
          solve each of them once more beyond it: the least electrical energy within its slowest point's time plus
          an equal share of the slack (not counted in max_points).
  allow_incomplete:
    type: boolean
    description: >-
      End a run with status 0 even if a station is incomplete (some segment has no trajectory).
      By default such a run prints which segments failed and why, and ends with status 1;
      set this for sweeps that expect some settings to fail.
    default: false
required: [stations]

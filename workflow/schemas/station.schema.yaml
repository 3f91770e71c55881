$schema: "https://json-schema.org/draft/2020-12/schema"
title: ecomotion station
description: >
  One robot station: robot, tool, cell geometry, home configuration and weld
  sequence, plus the discretisation, clearance and energy weights to compute.
  A station with several robots (a cell) lists them under robots: instead,
  each entry with name, avoid (coordinated or static), robot, tool, home and
  welds; every robot is then checked against this schema as a one-robot
  station named <station>.<robot> (ecomotion.station.cell).
  Lengths in metres, angles in degrees (keys say their unit), masses in kg.
  Poses are given in the station (world) frame unless a key says otherwise.
  The file is UTF-8 text of at most 1 MiB, a mapping may not repeat a key,
  every number must be finite (no .nan or .inf), and a station has at most
  500 environment bodies, 10 tool bodies and 200 welds. A body more than 100
  times the robot's reach across, or that far from its base, is refused as a
  unit mistake (millimetres), and so is a tool part beyond the arm's reach.
type: object
additionalProperties: false
required: [robot, tool, home, welds]
$defs:
  vec3:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  pose:
    type: object
    description: A rigid placement, translation then rotation (roll-pitch-yaw about fixed x, y, z, in degrees).
    additionalProperties: false
    properties:
      xyz: {$ref: "#/$defs/vec3", description: "Translation [m].", default: [0.0, 0.0, 0.0]}
      rpy_deg: {$ref: "#/$defs/vec3", description: "Roll, pitch, yaw [deg].", default: [0.0, 0.0, 0.0]}
    default: {}
  shape:
    type: object
    description: >
      A collision body: box (size), cylinder (radius, length, along its local z),
      sphere (radius), capsule (radius, length) or mesh (file: STL or OBJ, relative
      to the station file; scale). Placed by xyz and rpy_deg. A mesh counts as its
      surface (it has no inside): it needs at least one triangle of non-zero area,
      at most 20,000 triangles in all the station's meshes (tool and cell) together (decimate larger
      CAD meshes), and a closed mesh must not enclose the robot.
    additionalProperties: false
    required: [type]
    properties:
      name: {type: string, description: "Name used in messages and reports."}
      type: {enum: [box, cylinder, sphere, capsule, mesh], description: "Kind of body."}
      size: {$ref: "#/$defs/vec3", description: "Box edge lengths [m]."}
      radius: {type: number, description: "Radius [m] of a cylinder, sphere or capsule."}
      length:
        type: number
        description: >
          Length [m] along the body's local z, centred on its placement: of a cylinder its whole length; of a
          capsule the cylindrical part only, between the centres of its two hemispherical caps (the capsule
          spans length + 2 radius: a capsule of radius 0.008 and length 0.024 at z = 0.43 reaches from 0.41
          to 0.45).
      file: {type: string, description: "Mesh file (STL or OBJ), relative to the station file."}
      scale: {type: number, description: "Uniform scale of the mesh vertices (0.001 for a mesh in millimetres).", default: 1.0}
      xyz: {$ref: "#/$defs/vec3", description: "Position of the body's centre [m].", default: [0.0, 0.0, 0.0]}
      rpy_deg: {$ref: "#/$defs/vec3", description: "Orientation of the body [deg].", default: [0.0, 0.0, 0.0]}
  joint_limit:
    type: object
    additionalProperties: false
    description: >
      Overrides of one joint's limits; missing entries keep the robot's own. A revolute joint takes
      position_deg, velocity_deg_s and torque_nm; a prismatic joint (a linear track or gantry axis)
      position_m, velocity_m_s and force_n. Keys of the other kind are refused.
    properties:
      position_deg:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        description: "Lower and upper position limit of a revolute joint [deg]."
      velocity_deg_s: {type: number, description: "Symmetric velocity limit of a revolute joint [deg/s]."}
      torque_nm: {type: number, description: "Symmetric torque limit of a revolute joint [Nm]."}
      position_m:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        description: "Lower and upper position limit of a prismatic joint [m]."
      velocity_m_s: {type: number, description: "Symmetric velocity limit of a prismatic joint [m/s]."}
      force_n: {type: number, description: "Symmetric force limit of a prismatic joint [N]."}
  configuration:
    type: array
    items: {type: number}
    description: >
      One value per moving joint, in the robot's joint order: degrees for a revolute joint, metres
      for a prismatic one (as a robot controller lists a linear axis beside the arm's angles).
  tcp_pose:
    type: object
    description: >
      A TCP target in the station frame. Either rpy_deg (full orientation of the
      TCP frame), or normal: the outward surface normal at the weld; the tool's z
      axis then points into the surface (along -normal), turned by spin_deg about
      it from the reference where the tool's x axis is as close as possible to the
      station's +x axis (or +y when the normal is along x).
    additionalProperties: false
    required: [xyz]
    properties:
      xyz: {$ref: "#/$defs/vec3", description: "TCP position [m]."}
      rpy_deg: {$ref: "#/$defs/vec3", description: "TCP orientation [deg]."}
      normal: {$ref: "#/$defs/vec3", description: "Outward surface normal: from the surface towards the tool (need not be unit length)."}
      spin_deg: {type: number, description: "Rotation about the tool axis [deg].", default: 0.0}
properties:
  name:
    type: string
    description: Station name used in reports; defaults to the file's stem.
  description:
    type: string
    description: Free text shown in reports.
    default: ""
  robot:
    type: object
    description: "The robot: a built-in model or a URDF, its base pose and limit overrides."
    additionalProperties: false
    properties:
      model:
        type: string
        description: >
          Built-in robot name: irb6640 (ABB IRB 6640-185/2.80, primitives), ur10 (Universal Robots UR10) or
          xarm7 (UFACTORY xArm 7), the last two read exactly as the installed example-robot-data package ships
          them (package:// mesh URIs, collision meshes). Exactly one of model and urdf.
      urdf:
        type: string
        description: >
          Path of a URDF file, relative to the station file (xacro files are refused: expand them first).
          Collision mesh URIs are resolved as ROS tools do: package://<name>/<path> inside the folder of
          package <name> (robot.packages, else a parent folder of the URDF called <name> or a folder <name>
          beside one, else ROS_PACKAGE_PATH), file:// and absolute paths as they are, other paths relative
          to the URDF's folder. The moving joints must form one serial chain (lock the joints of other
          branches) of revolute and prismatic joints with limits (no continuous, floating, planar or
          mimic joints), every moving link with a positive mass and a physical inertia, and a flange
          frame (robot.flange).
      packages:
        type: object
        description: >
          Folders of ROS packages named in package:// mesh URIs, by package name, relative to the station
          file (e.g. {ur_description: ../descriptions/ur_description}); searched before the URDF's parent
          folders and ROS_PACKAGE_PATH.
        additionalProperties: {type: string}
        default: {}
      flange:
        type: string
        description: The frame of the URDF the tool is mounted on (default tool0; the built-in xarm7's is link_eef).
      hull_tolerance_m:
        type: number
        description: >
          Each collision mesh of the robot and the tool is replaced by its convex hull, or by the hulls of up to
          8 pieces where the hull lies farther than this from the mesh [m]. The hulls contain the mesh, so a
          clearance measured on them is never above the mesh's.
        default: 0.01
      self_collision:
        type: object
        description: >
          How the link pairs checked for self collision are derived (as MoveIt's setup assistant does): pairs
          on one body, adjacent links (never the tool), pairs closer than d_c in every sampled configuration
          and pairs never closer than d_c + margin_m anywhere in the joint ranges are dropped, the rest checked.
          Cached per robot, tool and settings; the evidence (closest distance seen per pair) is written with the
          prepared station.
        additionalProperties: false
        properties:
          derive: {type: boolean, default: true, description: "Derive the pairs; false uses the robot's own list (a URDF: every pair two or more joints apart)."}
          margin_m: {type: number, minimum: 0, default: 0.005, description: "A pair never closer than d_c plus this is dropped [m]."}
          samples: {type: integer, minimum: 100, default: 10000, description: "Configurations sampled over the joint ranges."}
          seed: {type: integer, minimum: 0, default: 0, description: "Seed of the scrambled Sobol samples."}
          add:
            type: array
            description: Link pairs checked whatever the derivation decided.
            items: {type: array, items: {type: string}, minItems: 2, maxItems: 2}
            default: []
          remove:
            type: array
            description: Link pairs never checked whatever the derivation decided.
            items: {type: array, items: {type: string}, minItems: 2, maxItems: 2}
            default: []
        default: {}
      base: {$ref: "#/$defs/pose", description: "Placement of the robot's base_link in the station."}
      limits:
        type: object
        description: Per-joint overrides, keyed by joint name (e.g. joint_4).
        additionalProperties: {$ref: "#/$defs/joint_limit"}
        default: {}
      locked_joints_deg:
        type: object
        description: Revolute joints held fixed at the given angle [deg]; only the others move (e.g. the paper's two-joint case).
        additionalProperties: {type: number}
        default: {}
      locked_joints_m:
        type: object
        description: Prismatic joints (linear axes) held fixed at the given position [m]; none by default.
        additionalProperties: {type: number}
      self_collision_pairs:
        type: array
        description: >
          The whole list of link pairs checked for self collision, instead of deriving it (robot.self_collision);
          the tool's link is called tool.
        items:
          type: array
          items: {type: string}
          minItems: 2
          maxItems: 2
      motors:
        type: object
        description: >
          Motor and gearbox data for the electrical energy estimate (ecomotion/dynamics/energy.py): per joint of the
          robot (all its joints, locked ones included, in URDF order). Missing keys keep the built-in robot's
          defaults (robots/<model>/motors.yaml); a URDF robot without them gets no electrical energy.
          Electrical power per joint u qd + 3 R (u / (k_g k_t))^2, clipped at 0 unless braking is recovered.
        additionalProperties: false
        properties:
          gear_ratio:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            description: "Gear ratio k_g per joint, motor turns per joint turn [-] (a prismatic joint: motor radians per metre [1/m])."
          torque_constant_nm_a:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            description: "Motor torque constant k_t per joint, per RMS phase current [Nm/A]."
          resistance_ohm:
            type: array
            items: {type: number, minimum: 0}
            description: "Motor winding resistance per phase (line to neutral) per joint [ohm]; copper loss 3 R I_rms^2."
          braking_recovery:
            type: boolean
            description: "Whether braking (regenerated) power is recovered; if false it is lost (power clipped at 0 per joint)."
          recovery_efficiency:
            type: number
            minimum: 0
            maximum: 1
            description: "Fraction of the braking power recovered when braking_recovery is true [-]."
          rotor_inertia_kgm2:
            type: array
            items: {type: number, minimum: 0}
            description: >
              Rotor inertia J_m per joint, motor plus gearbox input side, about the motor shaft [kg m^2]; in the
              dynamics as the reflected inertia k_g^2 J_m (pinocchio's armature) when settings.drives.rotor_inertia is on.
          viscous_friction_nms_rad:
            type: array
            items: {type: number, minimum: 0}
            description: >
              Viscous friction F_v per joint at the joint side [Nm s/rad] (a prismatic joint: [N s/m]); friction
              torque F_v qd + F_c sign(qd) when settings.drives.friction is on.
          coulomb_friction_nm:
            type: array
            items: {type: number, minimum: 0}
            description: "Coulomb friction F_c per joint at the joint side [Nm] (a prismatic joint: [N])."
  tool:
    type: object
    description: The tool on the flange (tool0 frame, z out of the flange).
    additionalProperties: false
    required: [mass_kg]
    properties:
      name: {type: string, default: tool, description: "Tool name."}
      mass_kg: {type: number, description: "Tool mass [kg], added to the last link."}
      com: {$ref: "#/$defs/vec3", description: "Centre of mass in the flange frame [m].", default: [0.0, 0.0, 0.0]}
      inertia_kgm2:
        type: array
        items: {type: number}
        minItems: 6
        maxItems: 6
        description: "Inertia about the centre of mass, in the flange axes: ixx, iyy, izz, ixy, ixz, iyz [kg m^2]."
        default: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      tcp: {$ref: "#/$defs/pose", description: "Tool centre point frame in the flange frame."}
      collision:
        type: array
        description: >
          Collision bodies of the tool, placed in the flange frame. They must reach the TCP (some body
          within 1 mm of tool.tcp): the tool is modelled to its tip, and the tip is what touches the part
          at a weld (see settings.approach_mm).
        items: {$ref: "#/$defs/shape"}
        default: []
      tcp_outside_geometry:
        type: boolean
        description: >
          The TCP lies in free space on purpose (e.g. a laser focus), so the collision bodies need not
          reach it; no body is then exempt at the welds.
        default: false
  environment:
    type: array
    description: Static cell geometry (fixtures, parts, pillars, fences), placed in the station frame.
    items: {$ref: "#/$defs/shape"}
    default: []
  parked_robots:
    type: array
    description: >
      Other robots standing still in the cell, each at one configuration: their links and tools are
      cell bodies of this station. A station with several robots (robots:) fills this in for a robot
      with avoid: static (the others at their home); it can also be given by hand.
    items:
      type: object
      additionalProperties: false
      required: [name, robot, tool, joints_deg]
      properties:
        name: {type: string, description: "Name of the parked robot (its bodies are named <name>/<body>)."}
        robot: {$ref: "#/properties/robot"}
        tool: {$ref: "#/properties/tool"}
        joints_deg: {$ref: "#/$defs/configuration"}
  home:
    type: object
    description: The home configuration where the cycle starts and ends.
    additionalProperties: false
    required: [joints_deg]
    properties:
      joints_deg: {$ref: "#/$defs/configuration"}
  welds:
    type: array
    description: The weld sequence; each weld is a joint configuration or a TCP pose.
    items:
      type: object
      additionalProperties: false
      required: [name]
      properties:
        name: {type: string, description: "Unique weld name."}
        joints_deg: {$ref: "#/$defs/configuration"}
        tcp: {$ref: "#/$defs/tcp_pose"}
        approach_mm: {type: number, description: "This weld's approach and depart distance [mm], overriding settings.approach_mm."}
        process_time_s: {type: number, description: "This weld's process time [s] (the robot stands at the weld), overriding settings.process.weld_time_s."}
  settings:
    type: object
    description: Discretisation, clearance, energy weights and planner settings.
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        description: Intervals per phase of the midpoint discretisation (paper II-E).
        default: 50
      clearance_m:
        type: number
        description: Smallest allowed distance d_c between robot and environment, and between non-adjacent links [m].
        default: 0.01
      approach_mm:
        type: number
        description: >
          Approach and depart distance [mm]: every weld's approach point is its TCP pose moved back this far
          along the tool axis (along the surface normal); the moves between welds start and end there, and the
          straight moves in and out are the weld's approach and depart moves. More than d_c + 5 mm (the last
          d_c + 5 mm at the weld are where the tip may touch the part), or 0 with allow_zero_approach.
        default: 50.0
      allow_zero_approach:
        type: boolean
        description: Allow approach_mm 0 (the moves between welds then end at the welds, which keep d_c with the whole tool).
        default: false
      energy_weights:
        type: array
        items: {type: number}
        description: The energy weights c_e to sweep in J = integral of (1 + c_e u^T u) dt (objective paper).
        default: [0.0, 1.0e-9, 1.0e-8, 1.0e-7]
      objective:
        enum: [paper, electrical]
        description: >
          What steps (ii) and (iii) minimise: paper, the paper's J = T + c_e integral of u^T u dt, swept over
          energy_weights; or electrical, J = T + c_el E_el with E_el the electrical energy of the motor model
          (copper losses plus mechanical power per joint, braking power lost unless recovered) [J], swept over
          electrical_weights. The electrical objective needs robot.motors.
        default: paper
      electrical_weights:
        type: array
        items: {type: number}
        description: >
          The weights c_el [s/J] to sweep in J = T + c_el E_el (objective electrical): the price of a joule in
          seconds of travel time (1e-4 s/J: saving 10 kJ is worth 1 s).
        default: [0.0, 1.0e-4, 3.0e-4, 1.0e-3]
      torque_rate:
        type: object
        description: >
          The drives' torque-rate limit in steps (ii) and (iii), the verdict and the reports: the torque profile
          (the holding torques at rest and every interval's torque at its midpoint, linear between them) changes
          by at most u_max / ramp_time_s per second per joint.
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true, description: "Limit the torque rate (false: no limit)."}
          ramp_time_s:
            type: number
            exclusiveMinimum: 0
            default: 0.1
            description: >
              Shortest time a joint takes from zero to its full torque [s]: rho = u_max / ramp_time_s. Default 0.1 s,
              the period of a 10 Hz lowest structural mode of an arm of the IRB 6640's size.
          limits:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            description: "The limit per moving joint [Nm/s] ([N/s] for a prismatic joint), instead of ramp_time_s."
      drives:
        type: object
        description: >
          The drive model in the dynamics of steps (ii) and (iii), the verdict and the reports: the motors'
          rotor inertia and joint friction from robot.motors, and a braking_recovery over the robot's own. Both
          switches are auto by default: on for a robot whose motor data has them (the built-in IRB 6640), off for
          one without (a URDF robot without robot.motors). The paper's model (no drives) is drives: {rotor_inertia:
          false, friction: false} (the scenario paper of config/config.yaml).
        additionalProperties: false
        default: {}
        properties:
          rotor_inertia:
            enum: [true, false, auto]
            description: "Add the reflected rotor inertia k_g^2 J_m (robot.motors.rotor_inertia_kgm2) to every joint."
            default: auto
          friction:
            enum: [true, false, auto]
            description: "Add the joint friction F_v qd + F_c sign(qd) (robot.motors viscous and Coulomb friction)."
            default: auto
          braking_recovery:
            type: boolean
            description: "If given, overrides robot.motors.braking_recovery (whether braking power is recovered)."
      tracking:
        type: object
        description: >
          Tracking under model error (workflow rule track_trajectory; README "Tracking under model error"): every
          optimised motion is tracked by a time-varying LQR and by a per-joint PD, both with the nominal
          feedforward, on the nominal and on perturbed arms, and its tracked clearance is measured densely.
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true, description: "Track the station's motions (false: no tracking jobs)."}
          period_s:
            type: number
            default: 0.001
            description: "The controller period T [s] (industrial drives close their position loops at 0.5-4 ms)."
          bandwidth_hz:
            type: number
            exclusiveMinimum: 0
            default: 10.0
            description: >
              The bandwidth [Hz] of the PD (Kp = omega^2 J_jj, Kd = 2 zeta omega J_jj) and of the LQR's weights
              (Bryson's rule scaled so that a single joint's LQR is the same loop). 10 Hz: an industrial position
              loop kept below the lowest structural mode of an arm of the IRB 6640's size.
          damping: {type: number, exclusiveMinimum: 0, default: 1.0, description: "The damping ratio zeta of both loops."}
          perturbations:
            enum: [extremes, corners, montecarlo]
            default: extremes
            description: >
              The perturbed arms: extremes (the nominal arm, and every parameter at its upper or at its lower end, with
              the delay: 3 arms), corners (the nominal arm and all 64 corners of payload mass, its centre of mass on
              three axes, friction and rotor inertia, with the delay), montecarlo (the nominal arm and `samples`
              uniform draws in the ranges, seeded with `seed`, with the delay).
          samples: {type: integer, minimum: 1, default: 20, description: "Draws of montecarlo."}
          seed: {type: integer, minimum: 0, default: 0, description: "Seed of montecarlo's draws."}
          ranges:
            type: object
            additionalProperties: false
            default: {}
            description: "Half-ranges of the perturbations (README, ecomotion/tracking/perturb.py: why these)."
            properties:
              payload_mass: {type: number, minimum: 0, default: 0.2, description: "Relative payload mass error [-]."}
              payload_com_m: {type: number, minimum: 0, default: 0.02, description: "Payload centre-of-mass shift per flange axis [m]."}
              friction: {type: number, minimum: 0, default: 0.3, description: "Relative friction error (viscous and Coulomb) [-]."}
              rotor_inertia: {type: number, minimum: 0, default: 0.1, description: "Relative rotor inertia error [-]."}
          hold_s: {type: number, minimum: 0, default: 0.1, description: "The end held after each motion, settling measured [s]."}
          min_clearance_m:
            type: number
            default: 0.0
            description: >
              A motion whose tracked clearance on its worst arm falls below this [m] is flagged or refused
              (on_violation). 0: the tracked motion must not touch.
          on_violation:
            enum: [flag, refuse]
            default: flag
            description: >
              flag: the motion's verdict in the tracking tables is flagged; refuse: it is refused there, and the run's
              end summary names it and ends with status 1 (as an incomplete station, unless allow_incomplete). The
              optimised motion files are never changed.
      optimization:
        type: object
        description: >
          Settings of step (iii) over the built-in ones (ecomotion/ocp/trust_region.py, OcpSettings).
        additionalProperties: false
        default: {}
        properties:
          regularize:
            type: boolean
            default: true
            description: >
              Regularise the flat directions in the subproblems (the torque, velocity and acceleration terms of
              step iii, README). false: the subproblems minimise J alone (the wrist then swings freely).
          wrist_turns:
            type: boolean
            default: true
            description: >
              The wrist joints keep the velocity-tuned motion's turns: between two of its turning points (0.25 deg
              dead band) each wrist joint moves the way the tuned one does, and a wrist joint the tuned motion holds
              still stays within the band (docs/steps.md, "The wrist"). false: the paper's method, the wrist free
              but for the regularisation.
          max_iterations: {type: integer, minimum: 1, description: "Accepted trust-region steps at most."}
          rel_tol: {type: number, exclusiveMinimum: 0, description: "Converged: relative change of the solved objective below this."}
          method:
            enum: [ipopt, fatrop]
            description: >
              The solver of the trust-region subproblems. ipopt (the built-in default): IPOPT with MUMPS on the
              sparse NLP. fatrop: casadi's structure-exploiting interior-point solver on the same problem written
              stage by stage (ecomotion/ocp/stages.py), IPOPT where fatrop fails (docs/steps.md, "The subproblem
              solver": measured on stud_welding).
      process:
        type: object
        description: >
          The station's cycle besides the motions (station.parquet, summary, comparison.txt): the cycle time is
          travel between the welds + approach/depart moves + the welds' process times + fixed times, compared
          with the takt.
        additionalProperties: false
        default: {}
        properties:
          weld_time_s:
            type: number
            description: "Process time of every weld [s] (stud welding about 0.5-1 s); welds[].process_time_s overrides it. 0: not modelled."
            default: 0.0
          fixed_time_s:
            type: number
            description: "Fixed time of every cycle [s]: part transfer in and out, clamping, anything the robot waits for. 0: not modelled."
            default: 0.0
          takt_s:
            type: [number, "null"]
            description: "Takt time of the station [s]: the cycle time it must meet (the line's rate); null: no takt, no margin reported."
            default: null
      coordination:
        type: object
        description: >
          A station with several robots (robots:): how their cycles are kept apart in time. The meetings of
          every two blocks are certified down to resolution_s (their forbidden start offsets are then up to
          about twice that too wide); the waits are chosen by CP-SAT within time_limit_s.
        additionalProperties: false
        properties:
          resolution_s: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "Smallest time cell of the meeting search [s] (default 0.01)."}
          time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 3600, description: "Wall-time cap of the scheduling [s] (default 60)."}
      sequence:
        type: object
        description: >
          The weld order. given: the welds in the file's order. optimise: every ordered pair of welds (home
          included) is planned and velocity-tuned as its own job, the order is the travelling-salesman tour
          of least cost over those pairs (OR-Tools' routing solver, proved optimal by an exact solve up to
          13 welds), and steps (i)-(iii) run on that order. The weld configurations are the file order's
          (inverse kinematics seeded weld by weld along it) in both cases.
        additionalProperties: false
        default: {}
        properties:
          order:
            enum: [given, optimise]
            description: "given (the file's order) or optimise."
            default: given
          tour:
            enum: [closed, open]
            description: "closed: the cycle returns home after the last weld; open: it ends at the last weld (the move home is not part of the cycle and is not planned)."
            default: closed
          weight:
            type: number
            description: "The weight (c_e or c_el, as the objective) of the pair costs: the velocity-tuned objective J of every pair at this weight [s]; 0: the time-optimal travel time."
            default: 0.0
          time_limit_s:
            type: number
            description: "Wall-time cap of the routing search [s]; the search normally stops earlier, at solution_limit (deterministic); the order table says when the cap stopped it."
            default: 60.0
          solution_limit:
            type: integer
            description: "Solutions of the routing search's guided local search before it stops (the deterministic limit)."
            default: 1000
          seed:
            type: integer
            description: "Relabels the welds before the routing search (0: the file's labels); another seed is another deterministic search."
            default: 0
          precedence:
            type: array
            description: "Pairs [a, b] of weld names: weld a before weld b."
            default: []
            items: {type: array, items: {type: string}, minItems: 2, maxItems: 2}
          first: {type: [string, "null"], description: "The weld that comes first (null: any).", default: null}
          last: {type: [string, "null"], description: "The weld that comes last (null: any).", default: null}
      plant:
        type: object
        description: What the plant pays for the robot's motions (station.parquet, summary); the motion only, welding excluded.
        additionalProperties: false
        default: {}
        properties:
          cycles_per_year:
            type: number
            description: "Cycles of the station per year [1/year] (default: 55 jobs per hour, 2 shifts of 8 h, 230 days)."
            default: 200000
          price_per_kwh:
            type: number
            description: "Price of electrical energy per kWh, in the currency below (default: EU industrial order of magnitude)."
            default: 0.15
          currency:
            type: string
            description: "Currency of price_per_kwh."
            default: EUR
          co2_kg_per_kwh:
            type: number
            description: "Emission factor of the electricity [kg CO2 per kWh] (default: EU grid average order of magnitude)."
            default: 0.25
      planner:
        type: object
        description: Collision-free path planning (step i).
        additionalProperties: false
        default: {}
        properties:
          algorithm:
            enum: [RRTConnect, RRT, PRM, BITstar]
            description: OMPL planner.
            default: RRTConnect
          time_limit_s: {type: number, description: "Planning time limit per segment (straight-line check and planner) [s]; a segment not planned by then fails with time_limited planning.", default: 20.0}
          simplify_time_limit_s: {type: number, description: "Time limit of the path's simplification per segment [s]; past it the path shortened so far is kept (every edge certified) and its row says time_limited simplification. A path cut short depends on the machine's speed, so reruns may differ.", default: 30.0}
          seed: {type: integer, description: "Random seed; the same input gives the same path.", default: 1}
          range_rad: {type: number, description: "Planner step (RRT range) in joint space [rad]; 0 lets OMPL choose.", default: 0.0}
          simplify: {type: boolean, description: "Shortcut and reduce the path's vertices after planning.", default: true}

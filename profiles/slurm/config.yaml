# SLURM through snakemake-executor-plugin-slurm (pinned in pyproject.toml):
#   snakemake --profile profiles/slurm
# Run it on the login node, in a folder that the compute nodes see at the same path
# (a shared file system); without one, see docs/clusters.md, "Without a shared file system: S3".
executor: slurm
jobs: 100                 # at most this many SLURM jobs queued or running at once
latency-wait: 60          # a shared file system may show a job's outputs late
rerun-incomplete: true
show-failed-logs: true

# Every rule sets threads, mem_mb and runtime (minutes) from measurements
# (docs/clusters.md, "Threads and resources"); these apply only to a rule that does not.
default-resources:
  mem_mb: 1000
  runtime: 15
  # Set these for your cluster (or keep them unset: the plugin then uses the
  # cluster's default partition, and guesses the account from sacct):
  # slurm_partition: <partition>
  # slurm_account: <account>

# For the single-node SLURM of our tests (.ci/slurm_up.sh), which has no accounting
# database: `sacct` cannot answer, so job status comes from `squeue` (reliable while
# MinJobAge, 600 s there, is well above the polling interval), and no account is sent
# (plugin 2.8.0 accepts --slurm-no-account but does not consult it: no account goes out
# because none is given and sacct cannot guess one). On a cluster with accounting,
# delete these two lines: the plugin then uses sacct.
slurm-status-command: squeue
slurm-no-account: true

# Small jobs travel together (docs/clusters.md, "Profiles"): a station's tables and its Pareto plot are one SLURM
# job (they run one after the other). A group asks SLURM for the CPUs of the jobs in it that can run at
# the same time, so jobs that run side by side (a segment's tunings at every weight, the three
# collections) are not grouped: the group could ask for more CPUs than a node has and never start.
groups:
  - report_station=station_tables
  - plot_pareto=station_tables

# Local runs: `snakemake --profile profiles/local` (see docs/clusters.md, "Running on a cluster").
# Every rule but plot_segments (2 drawing processes from 8 segments on) runs single-threaded (threads: 1;
# Snakemake sets OMP_NUM_THREADS, OPENBLAS_NUM_THREADS, MKL_NUM_THREADS, ... to a job's
# threads), so --cores N runs N jobs side by side. Override on the command line, e.g. --cores 2.
cores: all
rerun-incomplete: true
show-failed-logs: true
latency-wait: 5

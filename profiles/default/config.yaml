# The workflow profile: Snakemake applies it to every run of this workflow (it finds
# profiles/default by itself), under --profile profiles/local or profiles/slurm alike.
# The greedy scheduler picks the ready jobs by priority and resources at every step; the default
# (an integer program solved by CBC at every step) cost the Snakemake process most of its CPU time
# on our DAGs of uniform single-threaded jobs, for no better order (README, "Overhead").
scheduler: greedy

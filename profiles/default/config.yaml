# The workflow profile: Snakemake applies it to every run of this workflow (it finds
# profiles/default by itself), under --profile profiles/local or profiles/slurm alike.
# Measured on make run's workflow (docs/performance.md, "Overhead"): the Snakemake process spent most of its
# 5 min of CPU re-running its scheduling loop. Every scheduling round starts a 1 s timer for the
# job-submission rate limit (default 100 jobs per 1 s), and every finished job adds one more such
# timer chain, so by the end of a run of N jobs the loop runs about N times a second, each time
# re-reading the inputs of every waiting job. The same limit of 100 submissions per second on
# average, over 5 s windows, wakes the loop five times less often.
max-jobs-per-timespan: "500/5s"
# Ready jobs are picked greedily by priority and resources: the default scheduler (an integer
# program solved by CBC in a subprocess at every round) buys nothing for uniform single-threaded jobs.
scheduler: greedy

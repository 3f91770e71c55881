"""What a workflow job gets: its output paths, its params, its log, and the same for a job run by hand.

Where its outputs go (:mod:`.layout`), its params (:mod:`.params`), its log (:mod:`.log`) and, for a
job run by hand, the same from the command line (:mod:`.standalone`, and :mod:`.compare` for a
comparison of two result trees); during a run, its progress line (:mod:`.progress`); at the end of a
run, which stations it left incomplete (:mod:`.outcome`).

What a job does is in :mod:`ecomotion.steps`. Nothing here imports snakemake, and this file imports
nothing, so that a job pays only for the modules it uses.
"""

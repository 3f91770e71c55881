"""The rates of what the exports write: the exported cycle's samples and the playback's frames.

Light (no library at all), so that the Snakemake process gives them to the jobs as params without
loading pandas, pinocchio or coal when it reads the workflow.
"""

#: samples per second of the exported cycle (:mod:`ecomotion.export.cycle`)
SAMPLE_RATE_HZ = 250.0
#: frames per second of the playback (:mod:`ecomotion.export.playback`)
FPS = 25.0

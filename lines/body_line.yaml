# The built-in line: the floor panel's stud welding, then the rear floor's, each a station run of its own
# (the same cached segment jobs); `snakemake results/lines/body_line/line.parquet`, or `lines: [body_line]`
# in the config (the default), writes the line table, its text and the takt figure.
name: body_line
description: Floor panel and rear floor stud welding of a car body line, two stations in flow order.
takt_s: 45.0  # 80 jobs an hour
stations:
  - station: stud_welding
  - station: rear_floor

$schema: "https://json-schema.org/draft/2020-12/schema"
title: ecomotion line definition (lines/<name>.yaml)
description: >
  A production line: stations in flow order, each run as its own DAG of cached segment jobs, with the
  line's takt and cycles per year. `snakemake results/lines/<name>/line.parquet` (or `lines: [<name>]`
  in the config) runs them all and writes the line table and its takt figure.
type: object
additionalProperties: false
required: [stations, takt_s]
properties:
  name: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "The line's name (default: the file name)."}
  description: {type: string, description: "What the line builds.", default: ""}
  takt_s:
    type: number
    description: "Takt time of the line [s]: every station must finish its cycle within it."
  cycles_per_year:
    type: number
    description: "Cycles of the line per year [1/year] (energy per year); default: 3600 / takt_s per hour, 2 shifts of 8 h, 230 days."
  stations:
    type: array
    minItems: 1
    description: The stations in flow order.
    items:
      type: object
      additionalProperties: false
      required: [station]
      properties:
        station: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "A station of stations_dir (a folder with station.yaml or a file <name>.yaml)."}
        scenario: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "The config scenario it runs in.", default: base}

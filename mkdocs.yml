# The documentation site: `make docs` builds it with `mkdocs build --strict` into site/ (git-ignored).
# It loads nothing from the network: no Google fonts (theme.font: false), no mermaid diagrams (Material would
# fetch mermaid from unpkg), and not Material's offline plugin (it adds a script from unpkg.com); so search
# needs the site served (python -m http.server -d site), from file:// it stays empty.
# tests/unit/test_docs.py checks the built pages for scripts, styles, fonts and images from the network.
site_name: ecomotion
site_description: Energy-efficient, collision-free robot motions between welds (a Snakemake workflow)
docs_dir: docs
site_dir: site
use_directory_urls: false
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
extra_css:
  - stylesheets/extra.css
plugins:
  - search
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
# Strict builds fail on any of these: a link to a missing page or anchor, a page left out of the nav.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  not_found: warn
nav:
  - Home: index.md
  - Workflow, layout and caching: workflow.md
  - Station files: stations.md
  - The three steps: steps.md
  - Drives and the torque-rate limit: drives.md
  - Reports and tables: reports.md
  - Comparing scenarios and runs: compare.md
  - Lines and sequencing: lines.md
  - Energy at takt: takt.md
  - Two robots in one cell: cells.md
  - Tracking under model error: tracking.md
  - Robot programs: programs.md
  - Running on a cluster: clusters.md
  - When something is wrong: troubleshooting.md
  - Overhead: performance.md
  - Packaging: packaging.md
  - Architecture: architecture.md

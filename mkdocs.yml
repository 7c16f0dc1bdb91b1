site_name: vdlab user manual
site_description: An open vehicle dynamics laboratory - user manual
docs_dir: docs
site_dir: site
# the site is read from files (file://): plain .html links, no directory URLs
use_directory_urls: false
strict: true

theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
    - navigation.top
    - toc.follow
  palette:
    primary: indigo

plugins:
  - search
  - offline   # search index and assets usable from file:// (Material's offline plugin)
  - autorefs  # cross-references between the API pages (mkdocstrings)
  - mkdocstrings:  # the API reference, from the docstrings (no inventories: the build stays offline)
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            docstring_section_style: table
            extensions:
              - docs/griffe_rst.py:RstToMarkdown  # roles, math, doctests, simple tables -> Markdown
            filters: public  # a module's __all__ when it has one
            show_if_no_docstring: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_source: false
            show_bases: true
            heading_level: 2

hooks:
  - docs/hooks.py

exclude_docs: |
  /hooks.py
  /griffe_rst.py
  /generated/
  __pycache__/

validation:
  nav:
    omitted_files: info   # generated example pages are linked from examples/index.md
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.inlinehilite

extra_javascript:
  - javascripts/mathjax-config.js

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model:
      - Overview and state: model/index.md
      - Body: model/body.md
      - Suspension: model/suspension.md
      - Wheels and tire contact: model/wheels.md
      - Tire models: model/tires.md
      - Powertrain: model/powertrain.md
      - Brakes and ABS: model/brakes.md
      - Electronic stability control: model/esc.md
      - Steering and aerodynamics: model/steering-aero.md
      - Driver model: model/driver.md
      - Road: model/road.md
      - Integration and the run loop: model/integrator.md
  - Reference:
      - Vehicle data: vehicle-data.md
      - Output channels: channels.md
      - Maneuvers: maneuvers.md
      - Model ladder and sweeps: models.md
      - Command line: cli.md
      - Reproducible runs: runs.md
      - FMU export: fmi.md
      - Step API, Gymnasium and OpenDRIVE: interfaces.md
  - API reference:
      - Overview: api/index.md
      - The vdlab package: api/vdlab.md
      - Tires: api/tires.md
      - From data to a vehicle: api/data-to-vehicle.md
      - Theory calculators:
          - The analysis package: api/analysis/index.md
          - Tires: api/analysis/tire_theory.md
          - Rolling resistance: api/analysis/resistance.md
          - Aerodynamics: api/analysis/aero.md
          - Longitudinal performance: api/analysis/performance.md
          - Braking: api/analysis/braking.md
          - Lateral dynamics: api/analysis/lateral.md
          - Understeer terms: api/analysis/understeer.md
          - Roll: api/analysis/roll.md
          - K&C rig: api/analysis/kc_rig.md
          - Vertical dynamics: api/analysis/vertical.md
          - Maneuver metrics: api/analysis/metrics.md
  - Theory:
      - Overview: theory/index.md
      - Tires: theory/tires.md
      - Resistances and aerodynamics: theory/resistances.md
      - Longitudinal performance: theory/performance.md
      - Braking: theory/braking.md
      - Lateral dynamics: theory/lateral.md
      - Vertical dynamics: theory/vertical.md
  - Worked examples: examples/index.md
  - Teaching with vdlab: assignments.md
  - Exercises:
      - About the exercises: exercises/index.md
      - Tires: exercises/tires.md
      - Aerodynamics: exercises/aerodynamics.md
      - Longitudinal performance: exercises/performance.md
      - Differentials and traction control: exercises/traction.md
      - Braking: exercises/braking.md
      - Lateral dynamics: exercises/lateral.md
      - Vertical dynamics: exercises/vertical.md
      - Control systems on and off: exercises/controls.md
      - Parameters from test data: exercises/fitting.md
      - Electric drive: exercises/electric.md
  - Validation: validation.md
  - Bibliography: bibliography.md

site_name: rotordrop
site_description: Rotor drops onto touchdown bearings of AMB machines, simulated in seconds
repo_url: https://github.com/rotordrop/rotordrop
docs_dir: docs
site_dir: site
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features: [navigation.sections, content.code.copy]
plugins:
  - search
  - mkdocs-jupyter:
      execute: true
      allow_errors: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            members_order: source
nav:
  - Home: index.md
  - Model: model.md
  - Contact and friction laws: laws.md
  - Bearings: bearings.md
  - Solver: solver.md
  - Inputs: inputs.md
  - Scenario fields: fields.md
  - Outputs: outputs.md
  - Metrics: metrics.md
  - Assessment: assessment.md
  - Studies: studies.md
  - Eccentric drops: eccentric.md
  - Coast-downs: coastdown.md
  - Reproduction of Pang et al. 2023: reproduction.md
  - Data: data.md
  - API reference: api.md
  - Tour (notebook): tour.ipynb
  - Developers:
      - Contracts: dev/contracts.md
      - Extending: dev/extending.md
markdown_extensions:
  - tables
  - toc: {permalink: true}
  - admonition
  - pymdownx.superfences
  - pymdownx.arithmatex: {generic: true}

site_name: foilkit
site_description: FOIL and Horn-clause learning with rules people can read; spatial facts; modal action models
docs_dir: docs
exclude_docs: |
  gen_api.py
nav:
  - Home: index.md
  - Tutorials:
      - 1. Kinship rules from a task directory: tutorials/01-kinship.md
      - 2. Background knowledge as Datalog: tutorials/02-datalog.md
      - 3. Learning from interpretations: tutorials/03-interpretations.md
      - 4. From a scene to spatial facts: tutorials/04-spatial-facts.md
      - 5. A modal action model of the room: tutorials/05-modal-model.md
      - 6. Reproducing the paper: tutorials/06-reproduce.md
      - 7. Tables in, rules out as SQL: tutorials/07-tables.md
      - 8. Rolling the model forward: planning: tutorials/08-planning.md
      - 9. Background knowledge only Prolog can run: tutorials/09-prolog-background.md
  - File formats: formats.md
  - FOIL 6 and foilkit: foil6.md
  - Scaling: scaling.md
  - Errors and exit codes: errors.md
  - API reference:
      - foilkit: api/foilkit.md
      - spatial: api/spatial.md
      - modal: api/modal.md
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

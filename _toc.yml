# Table of contents; book/_toc.yml is a symlink to this file.
format: jb-book
root: intro
chapters:
  - file: model
  - file: tsmodel
  - file: lmi
  - file: regulator
  - file: simulation
  - file: comparison
  - file: conclusions
  - file: other_systems
  - file: using_ts
  - file: api
  - file: scorecard
  - file: status

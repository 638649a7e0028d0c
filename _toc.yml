# Table of contents; book/_toc.yml is a symlink to this file.
# The reading path first (the scorecard right after the introduction), then
# the appendices, then the API reference as a part of its own: its pages are
# reached from the sidebar, never by "Next" (book/_ext/tspaper_navigation.py).
format: jb-book
root: intro
parts:
  - caption: The audit
    chapters:
      - file: scorecard
      - file: model
      - file: tsmodel
      - file: lmi
      - file: regulator
      - file: simulation
      - file: comparison
      - file: conclusions
  - caption: Appendices
    chapters:
      - file: other_systems
      - file: using_ts
      - file: status
  - caption: API reference
    chapters:
      - file: api

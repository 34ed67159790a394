# pre-commit hooks of spancheck (issue 30; https://pre-commit.com/#new-hooks). A repository
# that keeps rule tables in codes/ adds to its .pre-commit-config.yaml:
#
#   - repo: <this repository's URL>
#     rev: <tag or commit>
#     hooks:
#       - id: spancheck-codes-check
#
# The check validates every table of codes/ and runs their golden examples whenever a table
# changes (the whole directory: rule ids are unique across files). See docs/ci.md.
- id: spancheck-codes-check
  name: spancheck codes check
  description: Validate the rule tables of codes/ and run their golden examples.
  entry: spancheck codes check codes
  language: rust
  files: ^codes/.*\.toml$
  pass_filenames: false
- id: spancheck-codes-check-system
  name: spancheck codes check (spancheck on PATH)
  description: The same with an installed spancheck instead of a build by pre-commit.
  entry: spancheck codes check codes
  language: system
  files: ^codes/.*\.toml$
  pass_filenames: false

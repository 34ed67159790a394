# GitHub Actions composite action (issue 30): gate a rule-table change on what it does to the
# bridges of the last published assessment. Runs `spancheck codes check` on the tables, then
# `spancheck codes impact` against the given results.json, puts the impact table in the job
# summary and fails the job when a bridge gets worse. The work is .ci/impact-gate (which
# tests/it/impact.rs runs locally); docs/ci.md shows a workflow and the GitLab equivalent.
name: spancheck impact gate
description: >-
  Check spancheck rule tables and fail when a change makes a bridge of the last published
  assessment worse (a verdict that flips to fail, a permissible speed that falls).
inputs:
  results:
    description: Path of the last published results.json (download it in an earlier step).
    required: true
  codes:
    description: Directory of the rule tables of the change.
    required: false
    default: codes
  baseline-ref:
    description: >-
      Git ref whose copy of the tables the results were computed from, for the rule-by-rule
      diff (e.g. origin/main; needs the ref fetched). Empty: the diff is by hash where the
      manifest's tables are not at hand.
    required: false
    default: ''
  inventory:
    description: The inventory of the results (default the path their manifest names).
    required: false
    default: ''
  spancheck:
    description: A spancheck binary to use; empty installs this action's version with cargo.
    required: false
    default: ''
runs:
  using: composite
  steps:
    - name: Install spancheck
      if: inputs.spancheck == ''
      shell: bash
      run: cargo install --locked --path "$GITHUB_ACTION_PATH" --root "$RUNNER_TEMP/spancheck"
    - name: Rule tables and their impact
      shell: bash
      env:
        SPANCHECK: ${{ inputs.spancheck != '' && inputs.spancheck || format('{0}/spancheck/bin/spancheck', runner.temp) }}
        RESULTS: ${{ inputs.results }}
        CODES: ${{ inputs.codes }}
        BASELINE_REF: ${{ inputs.baseline-ref }}
        INVENTORY: ${{ inputs.inventory }}
      run: |
        args=(--results "$RESULTS" --codes "$CODES")
        if [[ -n $BASELINE_REF ]]; then args+=(--baseline-ref "$BASELINE_REF"); fi
        if [[ -n $INVENTORY ]]; then args+=(--inventory "$INVENTORY"); fi
        "$GITHUB_ACTION_PATH/.ci/impact-gate" "${args[@]}"

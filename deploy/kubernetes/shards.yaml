# spancheck on Kubernetes, step 1 of 2: the shards as an Indexed Job.
#
#   kubectl apply -f shards.yaml
#   kubectl wait --for=condition=complete job/spancheck-shards --timeout=24h
#   kubectl apply -f merge.yaml          # step 2, once every index has succeeded
#
# Kubernetes runs `completions` pods (at most `parallelism` at a time) and gives each the
# environment variable JOB_COMPLETION_INDEX = 0 ... N-1; `spancheck assess --shard auto/N`
# runs shard K = JOB_COMPLETION_INDEX + 1 of N. Never set JOB_COMPLETION_INDEX (or
# SLURM_ARRAY_TASK_ID, which spancheck reads first) in `env`: every pod would run the same shard.
#
# PLACEHOLDERS to adapt (tests/it/deploy.rs checks that the two files agree):
#   image          an image with one spancheck build on its PATH (the same in merge.yaml);
#                  every shard and the merge must run the same build (merge refuses others).
#   claimName      a ReadWriteMany PersistentVolumeClaim (pvc.yaml), mounted at /audit, holding
#                  the inventory at $INVENTORY and the rule tables in codes/; the shards write
#                  parts/ there, the merge reads it.
#   completions    N, the number of shards, and SHARDS below: keep the two equal.
#   parallelism    how many shard pods run at once.
#   requests.cpu   threads per shard (CPUS follows it); memory: about 20 MB + 50 kB per run of
#                  the shard (measured, docs/scale-out.md).
#   ASSESS_OPTIONS options for every shard, space-separated, no quoting: --speeds 20:60:4 ...
#
# Exit codes: 0 (every bridge of the shard passes) and 1 (some fail) are results: the pod
# succeeds. 2 is bad input: the index fails at once (podFailurePolicy), a retry cannot help.
# 3 (internal error) or a lost node: the index is retried up to backoffLimitPerIndex times.
# backoffLimitPerIndex is beta from Kubernetes 1.29 and GA in 1.33, podFailurePolicy GA in
# 1.31 (kubernetes.io blog, 2023-08-21 and 2025-05-13); on older clusters delete both fields
# and set backoffLimit instead.
apiVersion: batch/v1
kind: Job
metadata:
  name: spancheck-shards
  labels:
    app.kubernetes.io/name: spancheck
    app.kubernetes.io/component: shard
spec:
  completionMode: Indexed
  completions: 64
  parallelism: 16
  backoffLimitPerIndex: 2
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes:
          containerName: shard
          operator: In
          values: [2]
  template:
    metadata:
      labels:
        app.kubernetes.io/name: spancheck
        app.kubernetes.io/component: shard
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/spancheck:0.1.0
          workingDir: /audit
          env:
            - name: SHARDS
              value: "64"
            - name: INVENTORY
              value: bridges/network.toml
            - name: ASSESS_OPTIONS
              value: ""
            - name: CPUS
              valueFrom:
                resourceFieldRef:
                  containerName: shard
                  resource: requests.cpu
            # One date for every shard, so the merged bytes are reproducible (optional).
            - name: SOURCE_DATE_EPOCH
              value: "1765584000"
          command: ["/bin/sh", "-c"]
          args:
            - |
              # ASSESS_OPTIONS is split into words on purpose.
              # shellcheck disable=SC2086
              spancheck assess "$INVENTORY" --codes codes --shard "auto/$SHARDS" --out parts \
                --jobs "$CPUS" --quiet $ASSESS_OPTIONS
              rc=$?
              echo "spancheck shard $((JOB_COMPLETION_INDEX + 1))/$SHARDS: assess exit $rc" >&2
              if [ "$rc" -le 1 ]; then exit 0; fi
              exit "$rc"
          resources:
            requests:
              cpu: "4"
              memory: 4Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: audit
              mountPath: /audit
      volumes:
        - name: audit
          persistentVolumeClaim:
            claimName: spancheck-audit

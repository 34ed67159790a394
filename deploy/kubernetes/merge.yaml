# spancheck on Kubernetes, step 2 of 2: merge the shards' partial files.
#
#   kubectl wait --for=condition=complete job/spancheck-shards --timeout=24h
#   kubectl apply -f merge.yaml
#   kubectl logs job/spancheck-merge     # the summary table; results in /audit/results/
#
# Kubernetes has no dependency between Jobs: apply this after the shards' Job is complete (as
# above, or with a workflow engine such as Argo Workflows). Merge checks that parts/ holds all
# N shards once, from the same inventory, rule tables, settings and build, and that the inputs
# on the volume are unchanged; it refuses with exit 2 naming the file otherwise
# (docs/scale-out.md, "What merge checks"). Its exit code is the unsharded assess's: 0 every
# bridge passes, 1 at least one fails (the Job shows Failed; the results are complete), 2
# refused, 3 internal error. backoffLimit 0: a retry would give the same answer.
#
# PLACEHOLDERS: image and claimName as in shards.yaml (the same values); memory: merge holds
# every result in memory, roughly 2-3 times the sum of the partial files (docs/scale-out.md).
apiVersion: batch/v1
kind: Job
metadata:
  name: spancheck-merge
  labels:
    app.kubernetes.io/name: spancheck
    app.kubernetes.io/component: merge
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: spancheck
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/spancheck:0.1.0
          workingDir: /audit
          command: ["spancheck", "merge", "parts", "--out", "results", "--format", "json,html"]
          resources:
            requests:
              cpu: "1"
              memory: 8Gi
            limits:
              memory: 8Gi
          volumeMounts:
            - name: audit
              mountPath: /audit
      volumes:
        - name: audit
          persistentVolumeClaim:
            claimName: spancheck-audit

# The shared volume of shards.yaml and merge.yaml (an example: storage is site-specific).
#
# It must be ReadWriteMany: every shard pod, on whichever node, writes its own files into
# parts/ on it at the same time (distinct files, no locking; an atomic rename within the
# directory), and the merge reads them all. Put the inventory (INVENTORY in shards.yaml) and
# the rule tables (codes/) on it before applying shards.yaml, e.g. from a helper pod with
# `kubectl cp`.
#
# PLACEHOLDERS: storageClassName (a class that offers ReadWriteMany: NFS, CephFS, a cloud
# file service), storage (the partial files are about 20 kB per run, results/ as much again).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: spancheck-audit
  labels:
    app.kubernetes.io/name: spancheck
spec:
  accessModes: [ReadWriteMany]
  storageClassName: shared-files
  resources:
    requests:
      storage: 50Gi

# The shared volume the shards write to and the merge reads from.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: smartjoint-study
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi

# A robustness study as a Kubernetes Indexed Job: `completions` shards, each pod
# finding its shard in JOB_COMPLETION_INDEX (set by Kubernetes for Indexed
# Jobs) with --shard-count equal to `completions`. The shards land on a shared
# volume; merge them afterwards with
#   smartjoint robustness merge /study/robustness-shard-*-of-8.json --out /study
# (for example as a second Job, once this one has completed).
apiVersion: batch/v1
kind: Job
metadata:
  name: smartjoint-robustness
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: smartjoint:latest # an image with the smartjoint binary on its PATH
          command: ["smartjoint", "robustness"]
          args:
            - "--runs=1000"
            - "--spread=0.3"
            - "--scenario=sine-0.04"
            - "--seed=1"
            - "--shard-count=8" # must equal completions
            - "--threads=2"
            - "--out=/study"
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: smartjoint-study

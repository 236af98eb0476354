# A robustness study as a Kubernetes Indexed Job: `completions` shards, each pod
# finding its shard in JOB_COMPLETION_INDEX (set by Kubernetes for Indexed
# Jobs, 0-based; the files are numbered from 1) with --shard-count equal to `completions`. The shards land on the
# shared volume of study-pvc.yaml; merge-job.yaml merges them once this Job has
# completed (run-study.sh applies the three in order). The image is the one
# deploy/Containerfile builds.
apiVersion: batch/v1
kind: Job
metadata:
  name: smartjoint-robustness
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  # A failed shard is retried on its own, twice, without failing the others.
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: localhost/smartjoint:latest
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
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi # a 125-draw shard: 6.6 MB resident, 6.4 s on 2 threads (measured)
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: smartjoint-study

# The merge of the shards robustness-job.yaml wrote: one pod, after that Job
# has completed (run-study.sh waits for it). `robustness merge` refuses an
# incomplete or inconsistent set, naming the missing shard.
apiVersion: batch/v1
kind: Job
metadata:
  name: smartjoint-robustness-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: localhost/smartjoint:latest
          command: ["smartjoint", "robustness", "merge"]
          args:
            - "/study/robustness-shard-1-of-8.json"
            - "/study/robustness-shard-2-of-8.json"
            - "/study/robustness-shard-3-of-8.json"
            - "/study/robustness-shard-4-of-8.json"
            - "/study/robustness-shard-5-of-8.json"
            - "/study/robustness-shard-6-of-8.json"
            - "/study/robustness-shard-7-of-8.json"
            - "/study/robustness-shard-8-of-8.json"
            - "--out=/study"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: smartjoint-study

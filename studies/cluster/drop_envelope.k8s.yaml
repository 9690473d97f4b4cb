# Kubernetes Indexed Job: 8 completions, 8 in parallel; each pod runs one shard.
# Kubernetes sets JOB_COMPLETION_INDEX in each pod; the shard count is not in the
# environment, so it is passed as --shard-count (or GEARSIM_SHARD_COUNT).
# The results folder must be a shared volume (here a ReadWriteMany claim `gearsim-results`);
# the image must hold the gearsim binary and the studies/ folder.
#     kubectl apply -f studies/cluster/drop_envelope.k8s.yaml
# then, when the job is complete, from a pod or machine that mounts the volume:
#     gearsim study verify /results/drop_envelope
#     gearsim study envelope studies/drop_envelope.toml --out /results/drop_envelope
apiVersion: batch/v1
kind: Job
metadata:
  name: gearsim-drop-envelope
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: gearsim
          image: registry.example/gearsim:latest
          workingDir: /opt/gearsim
          command: ["gearsim", "study", "run", "studies/drop_envelope.toml",
                    "--out", "/results/drop_envelope", "--shard-count", "8",
                    "--resume", "--quiet"]
          resources:
            requests: { cpu: "4", memory: "1Gi" }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: gearsim-results }

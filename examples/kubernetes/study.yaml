# WHAT WAS AND WAS NOT RUN. This file has never been applied to a
# Kubernetes cluster: no cluster is reachable from the machines slushsim is
# developed and tested on, so neither the Job, the volume, the downward-API
# variable below nor the merge Job has run anywhere. What has run is what
# the pods run: `slushsim study --shard-count 4` with JOB_COMPLETION_INDEX
# set by hand to 0..3 into one directory, then `slushsim study merge`, whose
# rows equal a single-process study (crates/slushsim-cli/tests/it/study.rs,
# rows_do_not_depend_on_threads_or_shards, in CI), and the shards' lock
# (crates/slushsim/src/study/lock.rs). Treat the YAML as a starting point.
#
# A slushsim study as a Kubernetes Indexed Job: `completions` pods, each
# with its JOB_COMPLETION_INDEX (0..completions-1), run one shard each into
# a shared volume; `--shard-count` must equal `completions`. The volume
# needs ReadWriteMany (NFS, CephFS, …): every pod writes its own
# shards/K-of-N.csv under its own lock (shards/K-of-N.csv.lock). A pod
# replaced on another node would find its predecessor's lock held by
# "another host"; SLUSHSIM_LOCK_HOST (the completion index, below) makes
# the shard, not the pod, the host of the lock, so the replacement
# recovers it. A pod that is restarted
# (backoffLimitPerIndex) resumes its shard. When the Job has completed:
#
#   kubectl apply -f study.yaml -l step=shards
#   kubectl wait --for=condition=complete job/slushsim-study --timeout=1h
#   kubectl apply -f study.yaml -l step=merge
#
# (backoffLimitPerIndex needs Kubernetes 1.29 or later; drop it on older
# clusters, where backoffLimit then counts the failures of all pods.)
#
# The image only needs the slushsim binary (e.g. FROM debian:12-slim, COPY
# target/release/slushsim /usr/local/bin/). The study file is in a
# ConfigMap.
apiVersion: v1
kind: ConfigMap
metadata:
  name: slushsim-study-plan
  labels:
    step: shards
data:
  plan.toml: |
    [run]
    output_interval = 0.05
    [design]
    kind = "sobol"
    n = 256
    [[parameter]]
    key = "column.height_initial"
    distribution = "uniform"
    low = 0.02
    high = 0.06
    [[parameter]]
    key = "drive.drum_speed"
    from = 8.0
    to = 20.0
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: slushsim-study-data
  labels:
    step: shards
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: slushsim-study
  labels:
    step: shards
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: slushsim:latest
          command: ["slushsim", "study", "/plan/plan.toml", "--out", "/data/study",
                    "--shard-count", "4", "--threads", "1"]
          env:
            # the lock's host is the shard (its completion index), not the pod
            - name: SLUSHSIM_LOCK_HOST
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          resources:
            requests:
              cpu: "1"
          volumeMounts:
            - { name: plan, mountPath: /plan }
            - { name: data, mountPath: /data }
      volumes:
        - name: plan
          configMap: { name: slushsim-study-plan }
        - name: data
          persistentVolumeClaim: { claimName: slushsim-study-data }
---
# The merge: apply after the Job above has completed.
apiVersion: batch/v1
kind: Job
metadata:
  name: slushsim-study-merge
  labels:
    step: merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: slushsim:latest
          command: ["slushsim", "study", "merge", "/data/study"]
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: slushsim-study-data }

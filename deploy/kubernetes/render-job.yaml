# A sharded liar-gpu render as a Kubernetes Indexed Job, and its merge.
# See README.md, "Render farms". In short:
#
#   kubectl create configmap liar-scene --from-file=scene.toml=scenes/cornell_box.toml
#   kubectl apply -f deploy/kubernetes/render-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/liar-merge
#   (the image is image.exr / image.png on the liar-parts volume)
#
# One volume (or one directory) per render: the merge waits for 4 `.part`
# files, and would refuse parts of another render that were left there.
#
# Each pod renders shard $JOB_COMPLETION_INDEX of 4 (`--shard auto/4`) and
# writes its part to the shared volume. A pod that dies is retried alone
# (backoffLimitPerIndex) and its part replaces nothing else: parts are
# written under a temporary name and renamed when complete.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: liar-parts
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: liar-render
spec:
  completionMode: Indexed
  completions: 4          # N: keep equal to the N in --shard auto/N below
  parallelism: 4
  backoffLimitPerIndex: 2 # a failed shard is re-run alone (Kubernetes ≥ 1.29)
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: liar-gpu:0.1.0   # built from deploy/Containerfile
          args: ["render", "/scene/scene.toml", "--backend", "cpu", "--shard", "auto/4", "-o", "/parts/"]
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - { name: scene, mountPath: /scene, readOnly: true }
            - { name: parts, mountPath: /parts }
      volumes:
        - name: scene
          configMap:
            name: liar-scene
        - name: parts
          persistentVolumeClaim:
            claimName: liar-parts
---
# The merge: waits until all 4 parts are on the volume (a part appears only
# when its shard is complete), then merges them. It refuses a missing,
# duplicated or foreign part with exit code 2 and never overwrites a part.
apiVersion: batch/v1
kind: Job
metadata:
  name: liar-merge
spec:
  backoffLimit: 0
  activeDeadlineSeconds: 86400
  template:
    spec:
      restartPolicy: Never
      initContainers:
        - name: wait-for-parts
          image: liar-gpu:0.1.0
          command: ["/bin/sh", "-c"]
          args: ["until [ $(ls /parts/*.part 2>/dev/null | wc -l) -ge 4 ]; do sleep 10; done"]
          volumeMounts:
            - { name: parts, mountPath: /parts }
      containers:
        - name: merge
          image: liar-gpu:0.1.0
          command: ["/bin/sh", "-c"]
          args: ["liar-gpu merge /parts/*.part -o /parts/image.exr -o /parts/image.png"]
          volumeMounts:
            - { name: parts, mountPath: /parts }
      volumes:
        - name: parts
          persistentVolumeClaim:
            claimName: liar-parts

# A Kubernetes indexed Job that renders one dataset: each pod renders the
# shard given by its JOB_COMPLETION_INDEX (--shard auto, with --shards equal
# to .spec.completions) into one shared volume.
#
#     kubectl apply -f examples/kubernetes/office-indexed-job.yaml
#     # when it completes, in any pod or machine that mounts the volume:
#     sdgc-merge -n 100000 /data/office
#
# How many completions: frames per pod = frames / completions. 200 pods of
# 500 frames each keep every pod long enough to amortise its start and its
# image pull, and short enough that a pod lost to preemption costs little;
# parallelism is how many run at once (the cluster's free cores / 8).
# --resume: a pod restarted after a failure keeps the frames its shard
# finished and renders the rest.
# The volume must be shared (ReadWriteMany, e.g. NFS or CephFS): shards
# write disjoint files and one manifest each, so no locking is needed.
# The image is the Containerfile's: `scripts/container-image` builds
# localhost/sdgc:0.1.0 with podman (sdgc installed, examples/ in its
# working directory). Load it into each node's image store (`kind load`,
# `minikube image load`, `k3s ctr images import`), or push it to your
# registry and put that name here.
apiVersion: batch/v1
kind: Job
metadata:
  name: sdgc-office
spec:
  completionMode: Indexed
  completions: 200
  parallelism: 20
  backoffLimit: 20
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: sdgc
          image: localhost/sdgc:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["sdgc", "examples/office/scene.yaml", "-n", "100000", "--seed", "0",
                    "--shard", "auto", "--shards", "200", "-j", "8", "-o", "/data/office", "--resume"]
          resources:
            requests: {cpu: "8", memory: 2Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: sdgc-datasets}

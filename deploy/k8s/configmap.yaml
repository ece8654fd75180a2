# The service's limits as SWATCHD_* environment variables (the binary reads nothing else), sized
# for one pod of deployment.yaml (2 CPUs, 2 GiB): the output cap keeps a request's linear float
# images (16 bytes a pixel) well inside the memory limit.
apiVersion: v1
kind: ConfigMap
metadata:
  name: swatchd-limits
  labels:
    app.kubernetes.io/name: swatchd
data:
  SWATCHD_MAX_BODY_BYTES: "67108864"
  SWATCHD_MAX_JSON_DEPTH: "64"
  SWATCHD_MAX_IMAGE_PIXELS: "16777216"
  SWATCHD_MAX_TOTAL_PIXELS: "33554432"
  SWATCHD_MAX_MATERIALS: "1024"
  SWATCHD_MAX_IOR_VALUES: "64"
  SWATCHD_MAX_SWATCHES: "256"
  SWATCHD_MAX_OUTPUT_PIXELS: "16777216"
  SWATCHD_MAX_PARTS: "64"
  SWATCHD_MAX_ENVIRONMENT_BYTES: "33554432"
  SWATCHD_MAX_ENVIRONMENT_SIDE: "8192"
  # On SIGTERM renders in flight get this long to finish; deployment.yaml's
  # terminationGracePeriodSeconds covers preStop + this + a margin (checked by tests/manifests).
  SWATCHD_DRAIN_GRACE_MS: "30000"
  # Two render workers (2 CPUs): each is killed and restarted past this resident size, so that
  # together with the HTTP process they stay inside the 2 GiB limit of deployment.yaml. swatchd
  # derives the same cap from the pod's memory.max by itself ((2048 - 512) / 2); this states it.
  SWATCHD_WORKER_MEMORY_MB: "768"

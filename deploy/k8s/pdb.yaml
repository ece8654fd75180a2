# Voluntary disruptions (node drains, upgrades) take at most one pod at a time.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: swatchd
  labels:
    app.kubernetes.io/name: swatchd
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: swatchd

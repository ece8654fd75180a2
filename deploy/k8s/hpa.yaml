# Scale on CPU: rendering is CPU-bound on lavapipe. Scale up fast, down slowly (renders are
# bursty). docs/deploy.md says how to scale on queue depth instead, through the metrics.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: swatchd
  labels:
    app.kubernetes.io/name: swatchd
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: swatchd
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Pods
          value: 2
          periodSeconds: 60
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120

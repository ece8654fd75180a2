# Broken on purpose (tests/manifests/manifests.test.mjs), one typo per document: "replica" for
# "replicas", then "readinesProbe" for "readinessProbe". The JSON schemas let unknown fields
# through; the typed check must refuse each.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: broken-replica
spec:
  replica: 2
  selector:
    matchLabels:
      app: broken
  template:
    metadata:
      labels:
        app: broken
    spec:
      containers:
        - name: broken
          image: localhost/swatchd:latest
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: broken-probe
spec:
  selector:
    matchLabels:
      app: broken
  template:
    metadata:
      labels:
        app: broken
    spec:
      containers:
        - name: broken
          image: localhost/swatchd:latest
          readinesProbe:
            httpGet:
              path: /readyz
              port: 8080

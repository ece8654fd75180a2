# Broken on purpose: a Deployment without spec.selector, and a container without a name.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: broken
spec:
  template:
    spec:
      containers:
        - image: localhost/swatchd:latest

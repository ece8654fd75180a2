# swatchd on Kubernetes: a Kustomize base (docs/deploy.md). Use it from an overlay that sets the
# image (`images:`), the replica bounds and the limits; every file here is listed below, and
# tests/manifests checks that and validates each one against the Kubernetes schemas.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - configmap.yaml
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml

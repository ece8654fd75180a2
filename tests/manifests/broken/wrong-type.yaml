# Broken on purpose: a Service port must be an integer.
apiVersion: v1
kind: Service
metadata:
  name: broken
spec:
  selector:
    app: broken
  ports:
    - port: eighty
      targetPort: 8080

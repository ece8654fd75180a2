# One ClusterIP in front of the ready pods (readinessProbe), port 80 -> the pods' "http" port.
apiVersion: v1
kind: Service
metadata:
  name: swatchd
  labels:
    app.kubernetes.io/name: swatchd
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: swatchd
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP

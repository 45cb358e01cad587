# hopper workers: as many as `kubectl scale deployment/hopper-worker --replicas=N` asks, each one
# slot of as many solver threads as its CPU request. A worker told to stop (a scale-down, a
# drained node) checkpoints its job and hands it back at once (--grace-s 0); the job's next
# attempt continues from the checkpoint (docs/service.md, "Checkpoints").
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hopper-worker
  labels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: worker}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: worker}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      terminationGracePeriodSeconds: 60
      containers:
        - name: worker
          image: hopper:0.3.0
          command: [hopper-worker]
          args:
            - --token-file=/etc/hopper/worker-token/token
            - --threads=2
            - --slots=1
            - --grace-s=0
            - --checkpoint-interval-s=300
          env:
            - {name: HOPPER_SERVER, value: "hopper-server:50051"}
            - {name: HOPPER_TLS_CA, value: /etc/hopper/ca/ca.crt}
          volumeMounts:
            - {name: worker-token, mountPath: /etc/hopper/worker-token, readOnly: true}
            - {name: ca, mountPath: /etc/hopper/ca, readOnly: true}
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 4Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: worker-token
          secret: {secretName: hopper-worker-token, defaultMode: 0400}
        - name: ca
          secret: {secretName: hopper-ca, defaultMode: 0444}

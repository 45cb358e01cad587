# The hopper job server: one replica (the SQLite store is one file on one volume), its database on
# a persistent volume, its tokens and TLS from Secrets, health from `hopper health` (gRPC's own
# probe cannot verify TLS), the web dashboard on 8443 (HTTPS, the same certificate and tokens).
# deploy/README.md, "Kubernetes", lists the Secrets to create first.
apiVersion: v1
kind: Service
metadata:
  name: hopper-server
  labels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: server}
spec:
  selector: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: server}
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
    - name: dashboard  # docs/dashboard.md: HTTPS, the gRPC port's certificate
      port: 8443
      targetPort: dashboard
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hopper-server
  labels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: server}
spec:
  serviceName: hopper-server
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: server}
  template:
    metadata:
      labels: {app.kubernetes.io/name: hopper, app.kubernetes.io/component: server}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001  # the volume is writable, the Secrets readable (root:10001, 0440)
      # SIGTERM: no new leases, calls in flight finish; running jobs go on after the restart.
      terminationGracePeriodSeconds: 30
      containers:
        - name: server
          image: hopper:0.3.0
          command: [hopper-server]
          args:
            - --db=/var/lib/hopper/jobs.db
            - --listen=0.0.0.0:50051
            - --tokens=/etc/hopper/tokens/tokens
            - --tls-cert=/etc/hopper/tls/tls.crt
            - --tls-key=/etc/hopper/tls/tls.key
            - --http=0.0.0.0:8443
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: dashboard, containerPort: 8443}
          volumeMounts:
            - {name: data, mountPath: /var/lib/hopper}
            - {name: tokens, mountPath: /etc/hopper/tokens, readOnly: true}
            - {name: tls, mountPath: /etc/hopper/tls, readOnly: true}
            - {name: ca, mountPath: /etc/hopper/ca, readOnly: true}
          # SERVING once the store is open and takes writes; NOT_SERVING while its disk is full
          # or its database is locked (docs/service.md): not ready then, restarted if it lasts.
          readinessProbe:
            exec:
              command: [hopper, health, --server=127.0.0.1:50051, --tls-ca=/etc/hopper/ca/ca.crt,
                        --tls-server-name=hopper-server]
            periodSeconds: 10
          livenessProbe:
            exec:
              command: [hopper, health, --server=127.0.0.1:50051, --tls-ca=/etc/hopper/ca/ca.crt,
                        --tls-server-name=hopper-server]
            initialDelaySeconds: 10
            periodSeconds: 30
            failureThreshold: 4
          resources:
            requests: {cpu: 500m, memory: 256Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: tokens
          secret: {secretName: hopper-tokens, defaultMode: 0400}
        - name: tls
          secret: {secretName: hopper-server-tls, defaultMode: 0400}
        - name: ca
          secret: {secretName: hopper-ca, defaultMode: 0444}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 10Gi}

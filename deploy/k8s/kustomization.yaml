# kubectl apply -k deploy/k8s/   (after creating the Secrets: deploy/README.md, "Kubernetes")
resources:
  - server.yaml
  - workers.yaml

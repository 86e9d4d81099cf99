# The rollout workers: identical pods, one core each. `replicas` is the number of actors:
#   kubectl scale deployment/flotilla-actor --replicas=8
# adds workers to the running run (each takes its id from its pod name), and scaling down
# removes them; the learner trains on whoever is there.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: flotilla-actor
  labels:
    app.kubernetes.io/name: flotilla
    app.kubernetes.io/component: actor
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: flotilla
      app.kubernetes.io/component: actor
  template:
    metadata:
      labels:
        app.kubernetes.io/name: flotilla
        app.kubernetes.io/component: actor
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9465"
        prometheus.io/path: /metrics
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      # A stopping actor drains its queue to the learner first (up to a few seconds).
      terminationGracePeriodSeconds: 30
      containers:
        - name: actor
          image: flotilla:latest
          command:
            - /opt/flotilla/bin/flotilla-actor
            - --config
            - $(FLOTILLA_EXPERIMENT)
            - --run
            - $(FLOTILLA_RUN)
            - --actor-id-from-host
            - --metrics-port
            - "9465"
            - --metrics-address
            - 0.0.0.0
          env:
            - name: CYCLONEDDS_URI
              value: file:///etc/flotilla/cyclonedds.xml
            - name: FLOTILLA_RUN
              valueFrom:
                configMapKeyRef: {name: flotilla-config, key: FLOTILLA_RUN}
            - name: FLOTILLA_EXPERIMENT
              valueFrom:
                configMapKeyRef: {name: flotilla-config, key: FLOTILLA_EXPERIMENT}
          ports:
            - name: metrics
              containerPort: 9465
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: config, mountPath: /etc/flotilla}
      volumes:
        - name: config
          configMap:
            name: flotilla-config
            items:
              - {key: cyclonedds.xml, path: cyclonedds.xml}

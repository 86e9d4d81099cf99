# The learner: pods with stable names (flotilla-learner-0, -1, ...) and a persistent volume
# each for its run folder (metrics.csv, policy.pb, checkpoint/). After a restart a pod
# continues from its checkpoint (--resume-if-present); the actors keep their data meanwhile.
# With learner.replicas: R in the experiment, set `replicas: R` below: pod N is rank N (its
# ordinal), and rank 0 hosts the group's store on port 29500 (FLOTILLA_GROUP_STORE).
apiVersion: v1
kind: Service
metadata:
  name: flotilla-learner
  labels:
    app.kubernetes.io/name: flotilla
    app.kubernetes.io/component: learner
spec:
  clusterIP: None  # headless: DNS gives the pod's own address, which DDS unicast needs
  selector:
    app.kubernetes.io/name: flotilla
    app.kubernetes.io/component: learner
  ports:
    - name: metrics
      port: 9464
      protocol: TCP
    - name: group
      port: 29500
      protocol: TCP
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: flotilla-learner
  labels:
    app.kubernetes.io/name: flotilla
    app.kubernetes.io/component: learner
spec:
  serviceName: flotilla-learner
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: flotilla
      app.kubernetes.io/component: learner
  template:
    metadata:
      labels:
        app.kubernetes.io/name: flotilla
        app.kubernetes.io/component: learner
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: learner
          image: flotilla:latest
          command:
            - /opt/flotilla/bin/flotilla-learner
            - --config
            - $(FLOTILLA_EXPERIMENT)
            - --run
            - $(FLOTILLA_RUN)
            - --run-dir
            - /var/lib/flotilla/run
            - --resume-if-present
            - --metrics-port
            - "9464"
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
            # Read only with learner.replicas > 1: where rank 0's store is, and the address
            # this pod's gradient all-reduces use.
            - name: FLOTILLA_GROUP_STORE
              value: flotilla-learner-0.flotilla-learner:29500
            - name: FLOTILLA_GROUP_BIND
              valueFrom:
                fieldRef: {fieldPath: status.podIP}
          ports:
            - name: metrics
              containerPort: 9464
            - name: group
              containerPort: 29500
          resources:
            requests: {cpu: "2", memory: 4Gi}
            limits: {memory: 8Gi}
          volumeMounts:
            - {name: run, mountPath: /var/lib/flotilla}
            - {name: config, mountPath: /etc/flotilla}
      volumes:
        - name: config
          configMap:
            name: flotilla-config
            items:
              - {key: cyclonedds.xml, path: cyclonedds.xml}
  volumeClaimTemplates:
    - metadata:
        name: run
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests:
            storage: 20Gi

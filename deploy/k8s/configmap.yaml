# The Cyclone DDS configuration every Flotilla pod mounts at /etc/flotilla/cyclonedds.xml
# (CYCLONEDDS_URI points at it), on the pod's eth0. Pods have no multicast: discovery is
# unicast to the learner's stable DNS name (the headless Service in learner.yaml gives the
# StatefulSet's pod one); actors need only that peer, the learner answers whoever calls.
apiVersion: v1
kind: ConfigMap
metadata:
  name: flotilla-config
  labels:
    app.kubernetes.io/name: flotilla
data:
  # The run every actor joins and the experiment (a file in the image) both sides load.
  FLOTILLA_RUN: "paper-2usv"
  FLOTILLA_EXPERIMENT: "/opt/flotilla/deploy/configs/experiment_paper_2usv.textproto"
  cyclonedds.xml: |
    <?xml version="1.0" encoding="UTF-8" ?>
    <CycloneDDS xmlns="https://cdds.io/config">
      <Domain id="any">
        <General>
          <Interfaces>
            <NetworkInterface name="eth0"/>
          </Interfaces>
          <AllowMulticast>false</AllowMulticast>
          <MaxMessageSize>65500B</MaxMessageSize>
        </General>
        <Discovery>
          <ParticipantIndex>auto</ParticipantIndex>
          <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
          <Peers>
            <Peer Address="flotilla-learner-0.flotilla-learner"/>
          </Peers>
          <LeaseDuration>10s</LeaseDuration>
          <!-- Announce to the peers every second (default 30 s), so an actor that started
               before the learner finds it within a second of its start. -->
          <SPDPInterval>1s</SPDPInterval>
        </Discovery>
        <Internal>
          <SocketReceiveBufferSize min="default" max="4MB"/>
          <WriteBatch>true</WriteBatch>
        </Internal>
      </Domain>
    </CycloneDDS>

<?xml version="1.0" encoding="UTF-8" ?>
<!-- Template for several hosts or Kubernetes, where multicast is usually missing. It is
     the only configuration here that leaves loopback, so it lives with the cluster files
     (deploy/k8s/) and nothing uses it unless you point CYCLONEDDS_URI at it.
     Use it with:  export CYCLONEDDS_URI=file:///path/to/cluster.xml
     then start flotilla-learner on one host and flotilla-actor on the others.
     Edit the interface and the peer list for your network. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- The interface that reaches the other hosts (e.g. eth0), or autodetermine="true". -->
      <Interfaces>
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <!-- Every host (DNS name or IP) that runs a learner; actors need only list the
           learner (discovery may be asymmetric). In Kubernetes use the learner Service's
           DNS name, e.g. flotilla-learner.default.svc.cluster.local. -->
      <Peers>
        <Peer Address="learner.example.internal"/>
      </Peers>
      <!-- A dead learner or actor is noticed after this long. -->
      <LeaseDuration>2s</LeaseDuration>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <WriteBatch>true</WriteBatch>
    </Internal>
  </Domain>
</CycloneDDS>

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
      <!-- Hosts to announce to (DNS names or IPs). Actors need only list the learner's host:
           the learner answers whoever contacts it. In Kubernetes, the learner pod's name
           under its headless Service, e.g. flotilla-learner-0.flotilla-learner. -->
      <Peers>
        <Peer Address="learner.example.internal"/>
      </Peers>
      <!-- A host silent for this long is forgotten: a link down for less loses nothing (the
           writers hold the data), a dead process is noticed by its 1 s writer liveliness. -->
      <LeaseDuration>10s</LeaseDuration>
      <!-- Announce to the peers every second (default 30 s): a process that started before
           its peer finds it within a second of the peer's start. -->
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <WriteBatch>true</WriteBatch>
    </Internal>
  </Domain>
</CycloneDDS>

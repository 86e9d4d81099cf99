<?xml version="1.0" encoding="UTF-8" ?>
<!-- One-box default (used when CYCLONEDDS_URI is unset): nothing leaves loopback.
     Unicast discovery over 127.0.0.1 needs ParticipantIndex auto; 60 allows many
     processes per host. A receive-buffer minimum above net.core.rmem_max would make
     participant creation fail, hence min="default". -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>2s</LeaseDuration>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <WriteBatch>true</WriteBatch>
    </Internal>
  </Domain>
</CycloneDDS>

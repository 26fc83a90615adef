<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for `vergence run` of a cooperative-grid scenario (two vehicle processes on one
     machine): the loopback interface only, no multicast, unicast discovery to 127.0.0.1 only.
     Nothing leaves the machine. The parent sets CYCLONEDDS_URI=file://<this file>. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

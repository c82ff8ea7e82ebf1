<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for longmapd and `longmap echo`: loopback only, so the pose stream never leaves
     the robot unless this file says so (CYCLONEDDS_URI=file://.../cyclonedds.xml). Without
     multicast on lo every participant needs an index: up to 32 participants per host and domain.
     To publish to another computer, name its interface instead of lo and list its peers. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

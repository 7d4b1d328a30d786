<!-- Cyclone DDS on this machine only: the loopback interface, no multicast,
     unicast discovery of 127.0.0.1 (up to 100 participants). For dds_sink /
     dds_source between processes of one machine, and what the tests, the
     latency benchmark and scripts/dds_split_check.sh use:
       CYCLONEDDS_URI=file://$PWD/configs/dds/loopback.xml graspflow run ... -->
<CycloneDDS>
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>

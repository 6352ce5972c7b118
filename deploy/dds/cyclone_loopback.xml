<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration for the pkm-cell's Cyclone backend (graph: dds { backend: CYCLONE }):
     loopback only. UDP on 127.0.0.1, no multicast, discovery by unicast to 127.0.0.1 probing
     participant indices 0..MaxAutoParticipantIndex (each participant takes the first free one).
     See ../shared/design/dds-notes.md; the loopback-watch test runs the cell with it. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- A graph's nodes, pkmctl and a few tools on one domain. -->
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>

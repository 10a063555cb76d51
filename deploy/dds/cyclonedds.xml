<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS 0.10 configuration for uavloc (the facts behind each setting: docs/dds-notes.md).
  Loaded by common/bus/cyclonedds/ unless CYCLONEDDS_URI is set; topic QoS is
  set in code from common/bus/topics.h.
  64 KB fragments, a 4 MB socket receive buffer and an 8 MB writer history
  high-water mark halve the round trip of 1.2 MB gradients / weights.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>64000B</FragmentSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="4MB"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
    <!--
      Where multicast is unavailable, list the peers in a second file appended to
      CYCLONEDDS_URI (AllowMulticast false, ParticipantIndex auto, Peers): the
      tested form is in docs/multihost.md (integration.multihost_unicast_cyclonedds).
    -->
  </Domain>
</CycloneDDS>

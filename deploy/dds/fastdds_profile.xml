<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for uavloc (measured in /work/shared/DDS_NOTES.md).
  Loaded by common/bus/fastdds/ unless FASTRTPS_DEFAULT_PROFILES_FILE points
  elsewhere; topic QoS (reliability, durability, depth) is set in code from
  common/bus/topics.h, on top of these defaults.
  - SHM segment 16 MB: the 512 KB default makes a 1.2 MB round trip ~35 ms,
    16 MB gives ~1 ms between Fast DDS processes.
  - UDP socket buffers 4 MiB (net.core.rmem_max here): the ~208 KB default
    loses fragments of 1.2 MB samples across vendors and makes round trips
    0.3-0.7 s.
  - PREALLOCATED_WITH_REALLOC: fastddsgen sizes unbounded sequences as 100
    elements, so plain PREALLOCATED fails for larger samples.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>uavloc_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>uavloc_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="uavloc_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>uavloc_shm</transport_id>
          <transport_id>uavloc_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <!--
          Optional explicit unicast peer (DDS_NOTES: the robust choice when
          multicast is unavailable). Listing initial peers replaces the default
          multicast discovery locator, so keep both:
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>239.255.0.1</address></udpv4></locator>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        -->
      </rtps>
    </participant>

    <data_writer profile_name="uavloc_writer" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="uavloc_reader" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>

<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for uavloc over UDP only: fastdds_profile.xml without
  the shared-memory transport (and without data sharing). Use it where the
  processes of one "host" must not reach those of another through /dev/shm:
  network namespaces on one machine (tests/integration/netns.sh), containers
  sharing /dev/shm. Select it with
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/fastdds_udp.xml
  Keep the settings in step with fastdds_profile.xml (DDS_NOTES measurements):
  - UDP socket buffers 4 MiB (net.core.rmem_max here): the ~208 KB default
    loses fragments of 1.2 MB samples and makes round trips 0.3-0.7 s.
  - PREALLOCATED_WITH_REALLOC: fastddsgen sizes unbounded sequences as 100
    elements, so plain PREALLOCATED fails for larger samples.
  - data_sharing OFF: Fast DDS 2.9 enables data sharing (files in /dev/shm)
    by itself for plain bounded types between participants it believes to be
    on one machine, which would bypass the network just as SHM does.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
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
          <transport_id>uavloc_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <data_writer profile_name="uavloc_writer" is_default_profile="true">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="uavloc_reader" is_default_profile="true">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>

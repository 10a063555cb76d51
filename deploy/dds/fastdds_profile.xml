<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for uavloc (the facts behind each setting: docs/dds-notes.md).
  Loaded by common/bus/fastdds/ unless FASTRTPS_DEFAULT_PROFILES_FILE points
  elsewhere; topic QoS (reliability, durability, depth) is set in code from
  common/bus/topics.h, on top of these defaults.
  - UDP only, no shared-memory transport and no data sharing, even on one
    machine: Fast DDS 2.9's SHM transport does not survive a kill -9 of a
    peer. A world killed and restarted under tests/integration/chaos.sh never
    received its agents' actions again through SHM (the agents wrote them,
    the world waited), while over UDP every restart recovered. docs/dds-notes.md
    measured UDP on loopback within ~20 % of SHM for 1.2 MB round trips
    (1.1-1.3 ms against 1.0 ms). It also keeps hosts that share /dev/shm
    (containers, the multi-host tests' network namespaces) on the network.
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
        <!--
          Optional explicit unicast peer (docs/dds-notes.md: the robust choice when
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
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!--
        Reliable-writer timings for lossy links (bench/bench_loss.sh, docs/multihost.md:
        with the defaults, 10 % datagram loss between hosts cut training from ~1,700 to
        ~170 env steps/s; with these it keeps ~87 %).
        - heartbeatPeriod 10 ms (default 3 s): a 1.2 MB gradient / weights sample is ~19
          fragments, so at 10 % loss most samples lose one; when the piggybacked
          heartbeat, the reader's ACKNACK or the repair itself is lost too, nothing
          asks for the rest until the next periodic heartbeat, and every training
          round (32 per update) waited seconds for it. Periodic heartbeats go out
          only while a sample is unacknowledged: an idle trainer sent as many
          datagrams with 10 ms as with 3 s (277 / 263 in 5 s); a loss-free training
          run sends more (~1.9x datagrams, each heartbeat ~100 bytes) because
          1.2 MB samples stay unacknowledged for a few periods each.
        - nackResponseDelay 0 (default 5 ms): repair as soon as a reader asks; each
          repair round of a round trip otherwise adds 5 ms to it.
      -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="uavloc_reader" is_default_profile="true">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!--
        heartbeatResponseDelay 0 (default 5 ms): answer a heartbeat with the ACKNACK
        (the list of missing fragments) at once; see the writer's timings above.
      -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>

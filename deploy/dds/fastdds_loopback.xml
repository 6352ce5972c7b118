<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback-only Fast DDS participant profiles for tests and demos (dds-notes.md): builtin
     transports off; unicast discovery to 127.0.0.1 only; no multicast locators. Loaded
     explicitly by pkm::runtime::Participant.
     pkm_loopback (the default): UDPv4 whitelisted to 127.0.0.1 only. With shared memory next to
     UDP (pkm_loopback_shm, the previous default) Fast DDS 2.9 sent every best-effort sample (the
     state) over both transports, so each reader process woke two receive threads per sample:
     ~30 instead of ~22 context switches per 1 kHz cycle of the cell, a longer hop and fewer
     lockstep cycles/s (bench/README.md, latency). The 4 MB socket buffers absorb the
     trajectory's start-up burst of setpoints (capped by net.core.rmem_max/wmem_max). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pkm_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- initial peers are probed on this many participant ids: a cell has ~8 processes -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pkm_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- UDP plus shared memory: the previous default, kept for comparisons (graph file
         dds { profile: "pkm_loopback_shm" }; nodes/runtime/test/latency_probe option "shm"). -->
    <participant profile_name="pkm_loopback_shm">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pkm_udp_loopback</transport_id>
          <transport_id>pkm_shm</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration>
              <sec>2</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="pkm_loopback">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pkm_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration>
              <sec>2</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>

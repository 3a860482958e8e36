<?xml version="1.0" encoding="UTF-8"?>
<!--
  trajswarm's default Fast DDS profile: every participant stays on this machine.
  Shared memory for data between local processes, UDPv4 bound to 127.0.0.1 for discovery (and as a
  fallback), no multicast, no builtin transports (they would announce on every interface).
  trajswarm::dds::make_participant() loads this file explicitly, takes the participant profile
  "trajswarm_participant" and refuses to start if the result is not loopback-only.
  Override with the TRAJSWARM_DDS_PROFILE environment variable or DdsSettings::profile_path.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
        <transport_descriptor>
            <transport_id>trajswarm_shm</transport_id>
            <type>SHM</type>
            <!-- Enough room for a few in-flight 64 KB fragments per reader. -->
            <segment_size>2097152</segment_size>
            <maxInitialPeersRange>32</maxInitialPeersRange>
        </transport_descriptor>
        <transport_descriptor>
            <transport_id>trajswarm_udp_loopback</transport_id>
            <type>UDPv4</type>
            <interfaceWhiteList>
                <address>127.0.0.1</address>
            </interfaceWhiteList>
            <!-- Unicast discovery probes participant indexes 0..31: room for ~16+ processes. -->
            <maxInitialPeersRange>32</maxInitialPeersRange>
        </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="trajswarm_participant">
        <rtps>
            <builtin>
                <discovery_config>
                    <!-- Dead participants drop out after 10 s instead of the default 20 s. -->
                    <leaseDuration>
                        <sec>10</sec>
                    </leaseDuration>
                    <leaseAnnouncement>
                        <sec>2</sec>
                    </leaseAnnouncement>
                </discovery_config>
                <!-- Port 0 = the RTPS well-known port for this domain and participant index. -->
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
            </builtin>
            <userTransports>
                <transport_id>trajswarm_shm</transport_id>
                <transport_id>trajswarm_udp_loopback</transport_id>
            </userTransports>
            <useBuiltinTransports>false</useBuiltinTransports>
        </rtps>
    </participant>
</profiles>

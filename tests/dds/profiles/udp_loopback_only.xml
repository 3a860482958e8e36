<?xml version="1.0" encoding="UTF-8"?>
<!-- Test profile: UDPv4 on 127.0.0.1 only (no shared memory), to exercise and time the UDP path. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
        <transport_descriptor>
            <transport_id>trajswarm_test_udp_only</transport_id>
            <type>UDPv4</type>
            <interfaceWhiteList>
                <address>127.0.0.1</address>
            </interfaceWhiteList>
            <maxInitialPeersRange>32</maxInitialPeersRange>
        </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="trajswarm_test_udp_only">
        <rtps>
            <builtin>
                <metatrafficUnicastLocatorList>
                    <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
                </metatrafficUnicastLocatorList>
                <initialPeersList>
                    <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
                </initialPeersList>
            </builtin>
            <userTransports>
                <transport_id>trajswarm_test_udp_only</transport_id>
            </userTransports>
            <useBuiltinTransports>false</useBuiltinTransports>
        </rtps>
    </participant>
</profiles>

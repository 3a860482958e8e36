<?xml version="1.0" encoding="UTF-8"?>
<!--
  NOT loopback: the positive control of tests/dds/loopback_only.sh. Used only by `dds_peer probe`
  inside the test's own network namespace, where 10.254.0.0/24 is a veth pair that leads nowhere.
  It shows that the interface counters the test watches do move when DDS sends off loopback.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
        <transport_descriptor>
            <transport_id>trajswarm_test_netns_probe</transport_id>
            <type>UDPv4</type>
            <interfaceWhiteList>
                <address>10.254.0.1</address>
            </interfaceWhiteList>
        </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="trajswarm_test_netns_probe">
        <rtps>
            <builtin>
                <metatrafficUnicastLocatorList>
                    <locator><udpv4><address>10.254.0.1</address></udpv4></locator>
                </metatrafficUnicastLocatorList>
                <initialPeersList>
                    <locator><udpv4><address>10.254.0.2</address></udpv4></locator>
                </initialPeersList>
            </builtin>
            <userTransports>
                <transport_id>trajswarm_test_netns_probe</transport_id>
            </userTransports>
            <useBuiltinTransports>false</useBuiltinTransports>
        </rtps>
    </participant>
</profiles>

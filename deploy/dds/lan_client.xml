<?xml version="1.0" encoding="UTF-8"?>
<!--
  TEMPLATE of trajswarm's LAN profile: a Discovery Server CLIENT. Do not use this file as it is;
  generate the profile of each host with
      deploy/dds/make_lan_profile.sh SERVER_IP SERVER_PORT LOCAL_IP > trajswarm-lan.xml
  which replaces @SERVER_IP@, @SERVER_PORT@ and @LOCAL_IP@ below (Fast DDS 2.9 does not expand
  environment variables in XML), checks the addresses and fills in the server's GUID prefix
  (44.53.00.5f.45.50.52.4f.53.49.4d.41 is the one `fastdds discovery -i 0` takes).

  Discovery goes only to the Discovery Server at @SERVER_IP@:@SERVER_PORT@ (unicast); data then
  flows directly between participants, unicast UDPv4, sent from and received on @LOCAL_IP@ only.
  No multicast, no builtin transports, no shared memory (every process, local or not, talks UDP).
  trajswarm::dds::make_participant() accepts it because the discovery protocol is CLIENT with an
  explicit server, and refuses it if any locator is 0.0.0.0 or multicast (docs/deploy.md).
  The participant profile keeps the default name (trajswarm_participant): giving the file as the
  programs' profile option is enough.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
        <transport_descriptor>
            <transport_id>trajswarm_udp_lan</transport_id>
            <type>UDPv4</type>
            <interfaceWhiteList>
                <address>@LOCAL_IP@</address>
            </interfaceWhiteList>
            <maxInitialPeersRange>32</maxInitialPeersRange>
        </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="trajswarm_participant">
        <rtps>
            <builtin>
                <discovery_config>
                    <discoveryProtocol>CLIENT</discoveryProtocol>
                    <discoveryServersList>
                        <RemoteServer prefix="@SERVER_PREFIX@">
                            <metatrafficUnicastLocatorList>
                                <locator>
                                    <udpv4>
                                        <address>@SERVER_IP@</address>
                                        <port>@SERVER_PORT@</port>
                                    </udpv4>
                                </locator>
                            </metatrafficUnicastLocatorList>
                        </RemoteServer>
                    </discoveryServersList>
                    <!-- Dead participants drop out after 10 s, as with the loopback profile. -->
                    <leaseDuration>
                        <sec>10</sec>
                    </leaseDuration>
                    <leaseAnnouncement>
                        <sec>2</sec>
                    </leaseAnnouncement>
                </discovery_config>
                <!-- Port 0 = the RTPS well-known port for this domain and participant index:
                     7400 + 250 * domain + 10 + 2 * index (user data: + 11 + 2 * index). -->
                <metatrafficUnicastLocatorList>
                    <locator>
                        <udpv4>
                            <address>@LOCAL_IP@</address>
                        </udpv4>
                    </locator>
                </metatrafficUnicastLocatorList>
            </builtin>
            <userTransports>
                <transport_id>trajswarm_udp_lan</transport_id>
            </userTransports>
            <useBuiltinTransports>false</useBuiltinTransports>
        </rtps>
    </participant>
</profiles>

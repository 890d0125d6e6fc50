<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast participant profile for the TOPSIDE computer of a split
  deployment (deploy/README.md). Endpoint QoS: qos.xml beside this file.

  * UDPv4 only, no shared memory. The topside runs few participants
    (topside logger, monitor, the setpoint tool), and in the two-namespace
    test rig (deploy/netns/split-test) the vehicle and topside share one
    kernel and one /dev/shm: with SHM on both sides Fast DDS would carry
    vehicle-topside traffic through shared memory and around the link the
    rig degrades.
  * UDPv4 to the vehicle, unicast only: the metatraffic unicast locator is
    given explicitly, so Fast DDS adds no multicast locator, and discovery
    goes to initial peers: the vehicle's address (HOLDFAST_DDS_PEERS or the
    peer flag) and this computer's own allowed addresses (its other processes;
    common/transport adds them). The tether or radio may not carry
    multicast at all, and nothing depends on it.
  * Interface allow-list: HOLDFAST_DDS_INTERFACES (or the interface flag) names
    this computer's address on the link, so DDS never announces or uses
    its other networks. Loopback is not in the list: a socket bound to the
    link address cannot send to 127.0.0.1, and this computer's processes
    reach each other at the link address, which stays reachable locally
    when the link is down (the kernel keeps its local route).
  * maxInitialPeersRange 16: each initial peer address is probed for
    participant ids 0..15 (the default 4 is fewer than the processes a
    computer may run).
  * Participant lease 5 s, announced every 1 s: a vehicle that vanishes is
    dropped after 5 s and rediscovered within about 1 s of the link
    returning (periodic announcements go to the initial peers).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>holdfast_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="holdfast_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>holdfast_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4/></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>

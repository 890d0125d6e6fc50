<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast participant profile for the VEHICLE computer of a split
  deployment (deploy/README.md). Endpoint QoS: qos.xml beside this file.

  * Shared memory between the vehicle's own processes (plant or hardware
    bridge, disturbance, controller, allocator, vehicle logger): the control
    loop never touches the network.
  * UDPv4 for the topside, unicast only: the metatraffic unicast locator is
    given explicitly, so Fast DDS adds no multicast locator, and discovery
    goes to initial peers: the topside's address (HOLDFAST_DDS_PEERS or the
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
    vehicle runs).
  * Participant lease 15 s, announced every 3 s (issue #13: it was 5 s and
    1 s; every announcement goes from every participant to every peer locator,
    and on a 64 kbit/s link those announcements were most of the traffic). A
    topside that vanishes is dropped after 15 s, so a link outage shorter than
    that loses no match and the data flows again as soon as the link returns;
    a longer one is rediscovered at the next announcement (3 s).
  * HOLDFAST_DDS_PEER_IDS (the environment file) limits how many participant
    ids of the other computer are probed (common/transport), instead of the
    16 above.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>holdfast_shm</transport_id>
        <type>SHM</type>
        <segment_size>33554432</segment_size>
        <port_queue_capacity>8192</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>holdfast_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="holdfast_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>holdfast_shm</transport_id>
          <transport_id>holdfast_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>15</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4/></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>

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
  * Participant lease 5 s, announced every 1 s: a topside that vanishes is
    dropped after 5 s; one that comes back is rediscovered within about 1 s
    of the link returning (periodic announcements go to the initial peers).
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

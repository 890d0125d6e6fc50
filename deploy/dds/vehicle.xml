<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast participant profile for the VEHICLE computer of a split
  deployment (deploy/README.md). Endpoint QoS: qos.xml beside this file.

  * Shared memory between the vehicle's own processes (plant or hardware
    bridge, disturbance, controller, allocator, vehicle logger): the control
    loop never touches the network.
  * UDPv4 for the topside, unicast only: the metatraffic unicast locator is
    given explicitly, so Fast DDS adds no multicast locator, and discovery
    goes to initial peers: 127.0.0.1 here (this computer's other processes)
    plus the topside's address from HOLDFAST_DDS_PEERS or dash-dash-peer. The tether
    or radio may not carry multicast at all, and nothing depends on it.
  * Interface allow-list: HOLDFAST_DDS_INTERFACES (or dash-dash-interface) lists
    127.0.0.1 and this computer's address on the link, so DDS never
    announces or uses the vehicle's other networks (a payload LAN, Wi-Fi on
    the bench). Loopback stays in the list: when the link goes down, its
    address disappears and the vehicle's processes still find each other.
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
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>

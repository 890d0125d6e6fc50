<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast participant profiles for the VEHICLE computer of a split
  deployment (deploy/README.md). Endpoint QoS: qos.xml beside this file.

  Two profiles (issue #13, the thin link):

  holdfast_participant (the default): every vehicle process (plant or
  hardware bridge, disturbance, navigator, controller, allocator, vehicle
  logger, the SIL supervisor).
  * Shared memory between them, UDPv4 on loopback only for their discovery:
    the interface allow-list is 127.0.0.1 and the initial peer is 127.0.0.1,
    both here, so these participants never announce themselves on the link,
    never answer the topside, and keep running when the link is down. The
    control loop never touches the network.
  * maxInitialPeersRange 16: the loopback peer is probed for participant ids
    0..15 (the default 4 is fewer than the processes a vehicle runs).
  * No --peer or --interface (HOLDFAST_DDS_PEERS / _INTERFACES) applies to
    this profile: common/transport refuses them with an error, because a
    profile that names its own interfaces already knows its addresses.
  * Participant lease 15 s, announced every 3 s, as on the link.

  holdfast_link: the one participant of holdfast-link (services/link), the
  only vehicle participant the topside sees. It relays the link-sized topics
  (state telemetry, controller and allocator status, events; setpoints and
  operator commands back).
  * UDPv4 only, unicast only: no shared memory (in the two-namespace test rig
    the topside is on the same host, and shared memory would bypass the
    shaped link), no multicast (the tether or radio may not carry it).
  * Its addresses come from holdfast-link's --link-peer and --link-interface
    (HOLDFAST_LINK_PEERS, HOLDFAST_LINK_INTERFACE in vehicle.env).
  * participantID 0: its ports are the first ones of the domain on the link
    address, which is all the topside probes (HOLDFAST_DDS_PEER_IDS=1 in
    topside.env). The vehicle's other participants bind 127.0.0.1 only, so
    the same port numbers on loopback do not collide.
  * Lease 15 s, announced every 3 s (issue #13: it was 5 s and 1 s). A
    topside that vanishes is dropped after 15 s, so a link outage shorter
    than that loses no match and data flows again as soon as the link
    returns; a longer one is rediscovered at the next announcement (3 s).
  Bytes per second on the link, before and after: bench/results.md, "thin-link".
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
        <transport_id>holdfast_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>holdfast_link_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="holdfast_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>holdfast_shm</transport_id>
          <transport_id>holdfast_loopback</transport_id>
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
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="holdfast_link">
      <rtps>
        <userTransports>
          <transport_id>holdfast_link_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <participantID>0</participantID>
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

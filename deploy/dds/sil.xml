<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast participant profile for the SIL: five processes on one machine.
  The endpoint QoS (lockstep, realtime, setpoint, logger, telemetry, link)
  is in qos.xml beside this file, shared with vehicle.xml and topside.xml;
  common/transport loads both and the code only names profiles.

  Why these values (Fast DDS 2.9.1 defaults in brackets):
  * Lockstep topics are reliable: every step needs its message. A reliable
    writer's default heartbeat period [3 s] would stall a lockstep step for
    seconds after one lost sample; 10 ms repairs it within a sample, and the
    reader answers heartbeats at once [5 ms delay].
  * Writers keep the last 1024 samples [1] (the sensors' 4096: four IMU
    samples a step) and never block: with KEEP_LAST a reliable writer
    overwrites its oldest sample instead of waiting for a slow reader, so
    the logger can never hold the control loop back. 1024 steps, not 64:
    a logger stalled for half a second mid-run then still repairs what it
    missed from the writers' history (docs/sil.md, safety behaviour). They
    are transient-local, so a logger or monitor that matches a little late
    still gets the first samples, and so are the lockstep control readers:
    each side of a match completes on its own, and a writer may publish step
    0 to the readers it has matched before the plant's or the allocator's
    reader is among them; a volatile reader would never get that sample and
    the run stalled at step 0 (issue #10). A restarted controller therefore
    sees old states (up to the writer's 1024) and answers the newest; the allocator ignores
    history older than the state the plant waits for.
  * Real-time control topics are best effort, KEEP_LAST 1: a late state or
    command is worthless; the newest one is what counts.
  * Shared memory is used between processes on this host (Fast DDS'
    builtin SHM transport, with UDPv4 on loopback for discovery). Segments of
    32 MiB [0.5 MiB] and receive queues of 8192 buffers [512] let the logger
    ride out a 300 ms stall at 25,000 messages/s (bench/results.md) without
    the transport dropping samples (Fast DDS warns "segment_size may be
    insufficient" when it has to; its one such warning per participant at
    the first send is harmless and filtered: docs/sil.md). Data sharing
    is off: plain shared-memory transport, so a slow reader can never hold
    a writer's buffers (and, measured in issue #14, data sharing made the
    lockstep run no faster: 9.1-9.3x against 9.8-10.3x real time).
  * Liveliness is automatic with a 1 s lease, so readers notice a dead writer.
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
        </builtin>
      </rtps>
    </participant>

  </profiles>
</dds>

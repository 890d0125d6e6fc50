<?xml version="1.0" encoding="UTF-8"?>
<!--
  Holdfast endpoint QoS, shared by every participant profile (sil.xml,
  vehicle.xml, topside.xml): common/transport loads qos.xml from the
  directory of the participant profile file, then that file. The reasons
  for the values are in sil.xml's header; the link profiles at the end are
  for the topside side of a lossy tether or radio (deploy/README.md).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Lockstep control topics: reliable, fast repair, never blocking. -->
    <data_writer profile_name="lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1024</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec></lease_duration><announcement_period><nanosec>250000000</nanosec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <initialHeartbeatDelay><nanosec>1000000</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><nanosec>0</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <!-- Transient-local, not volatile: discovery is two-sided, and a writer
         can publish step 0 before its own side of the match with this reader
         is complete (seen: the controller's command 0 reached the recorder
         but never the allocator, and the lockstep run stalled at step 0).
         A transient-local reader still gets that sample from the writer's
         history when the match completes. -->
    <data_reader profile_name="lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec></lease_duration><announcement_period><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Sensor samples (issue #11): the filter needs every one, in lockstep
         and in real time, so reliable like the lockstep topics, with a
         deeper history (up to six samples a step, more after a stall). -->
    <data_writer profile_name="sensors">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec></lease_duration><announcement_period><nanosec>250000000</nanosec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <initialHeartbeatDelay><nanosec>1000000</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><nanosec>0</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <!-- Transient-local for the same reason as the lockstep reader. -->
    <data_reader profile_name="sensors">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec></lease_duration><announcement_period><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Issue #13, real time: liveliness is not used in real time (the
         allocator's watchdog, the navigator and the controller use it in
         lockstep only), but every participant with an AUTOMATIC-liveliness
         writer sends a liveliness message (WLP) to every remote participant
         at the shortest announcement period among its writers. At 250 ms
         that was 4 messages a second from each vehicle process to the
         topside, about 4 kB/s of a 64 kbit/s link. The real-time profiles
         announce every 2 s (lease 5 s); the status topics, reliable like in
         lockstep, get the same in status_realtime. Lockstep keeps 1 s / 250 ms. -->
    <data_writer profile_name="status_realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <initialHeartbeatDelay><nanosec>1000000</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><nanosec>0</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <data_reader profile_name="status_realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Real-time control topics: the newest sample only. The readers are
         best effort, so the delivery is; the writer is RELIABLE because
         Fast DDS 2.9.1's best-effort (stateless) writer sends a reader on
         this host its samples over UDP on loopback, not shared memory
         (issue #14: strace shows one sendto per best-effort sample; 10,810
         UDP datagrams in a 10 s real-time sil, 529 with this writer, whose
         samples to a best-effort reader go by shared memory). KEEP_LAST 1
         never blocks a reliable writer either. -->
    <data_writer profile_name="realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
    </data_reader>

    <!-- The logger in real time: best effort like the control topics it
         records (so it can never slow their writers), but a deep reader
         history, so that a moment's scheduling delay of the logger's
         listener does not overwrite samples it has not taken yet (with the
         realtime profile's depth 1 it lost 3 and 181 of 1,200,000 at
         20,000 messages/s). -->
    <data_reader profile_name="logger_realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
    </data_reader>

    <!-- The logger's readers of controller_status and allocator_status in
         real time (issue #14): best effort from the reliable
         status_realtime writers, with logger_realtime's depth. Until issue
         #14 the logger read them with the reliable "logger" profile in both
         modes. At 100,000 messages/s offered, a quarter of them
         controller_status, the publisher then reached only about 75,000/s
         (both processes busy: 26 us of CPU a message between them, the
         reliable writer's shared-memory buffer recovery the largest part);
         with this profile 100,000/s, 9 us a message (bench/results.md,
         telemetry, whose baseline is this profile made reliable again).
         The writers stay reliable and transient-local for the monitors and
         the link; on this host shared memory loses nothing a best-effort
         reader keeps up with. What this reader gives up: a logger that
         matches late does not get the writer's last 64 statuses. -->
    <data_reader profile_name="logger_status_realtime">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
    </data_reader>

    <!-- Setpoints: reliable, the last one kept for late joiners. -->
    <data_writer profile_name="setpoint">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>500000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="setpoint">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- Operator commands (issue #12): reliable but VOLATILE, so that a
         command is never replayed to a late joiner (a stale "arm" must not
         arm a restarted vehicle). Readers, the logger's too, are volatile
         (a transient-local reader does not match a volatile writer). -->
    <data_writer profile_name="operator">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>500000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="operator">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Events (issue #12): reliable, the last 64 kept for a monitor or
         logger that joins late. -->
    <data_writer profile_name="events">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>500000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="events">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- The logger and monitors: reliable with a deep queue, so nothing is
         lost on this host, yet never able to block a KEEP_LAST writer. -->
    <data_reader profile_name="logger">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times>
        <heartbeatResponseDelay><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Decimated state for the topside (vehicle side writer): best effort,
         the newest only; a lost telemetry sample is replaced by the next.
         Liveliness as the control topics: a writer offering less than a
         reader requests does not match (the vehicle logger reads it with
         the realtime profile). -->
    <data_writer profile_name="telemetry">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>5</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <!-- Topside readers of status and telemetry across the link: best
         effort, so a lost sample is never repaired over a link that has no
         bandwidth to spare, and the vehicle's reliable writers send no
         heartbeats to the topside. A queue of 256 rides out a burst. -->
    <!-- Issue #13: the status topics sized for a thin link (controller_status_link,
         allocator_status_link). Best effort, newest only, and no liveliness QoS:
         AUTOMATIC liveliness makes every participant that has such a writer send
         liveliness messages (WLP) to every remote participant, which on a thin
         link costs more than the samples; the topside judges the link by the age
         of the newest sample instead. -->
    <data_writer profile_name="link">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="link">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>

<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 profiles of the fleet stack: transports, discovery and QoS. Every process loads
  this file when it makes its participant (idl/transport/profiles.hpp says where it looks:
  $FLEET_DDS_PROFILES_FILE, else build/config/dds/fleet.xml, which CMake links to this folder).
  Edit it, or point FLEET_DDS_PROFILES_FILE at a copy, to change transports and QoS without
  recompiling.

  Profile names:
    participant         every process's participant
    radio               a vehicle's DDS radio participant (fleet/coordination, fault commands),
                        always UDP: a neighbour killed mid-send must not stall it. Made only
                        in lockstep, or where a set gives it a profile other than participant
                        (shm); else the radio, like the world radio, is on the vehicle's
                        participant (vehicle/dds/dds_radio.hpp)
    plan lockstep coordination record command
                        one data_writer and one data_reader profile per topic kind
                        (idl/transport/topics.hpp says which topic is which kind)
  A profile set NAME (FLEET_DDS_PROFILE=NAME, the dds-profile option of run_mission.sh) overrides any of
  these with a profile named NAME.<role>; what it does not override is the default below.
  The default set is UDPv4 only with data-sharing off everywhere: lockstep runs are
  byte-for-byte reproducible, and a process killed inside a shared-memory critical section
  cannot stall the others (docs/running.md, "Flying a mission").

  Resource limits: KEEP_LAST topics keep `depth` samples for up to 300 keys (vehicles,
  obstacles); the recorded topics keep everything a slow recorder falls behind by.
  A multicast locator with port 0 gets the domain's user multicast port (7401 + 250 domain).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fleet_udp</transport_id>
        <type>UDPv4</type>
        <!-- The kernel's default socket buffers; a lockstep run gets 4 MiB from the launcher
             (FLEET_SOCKET_BUFFER_BYTES, idl/transport/domain.hpp says why) -->
      </transport_descriptor>
    </transport_descriptors>

    <!-- ===== participants ===== -->
    <participant profile_name="participant">
      <rtps>
        <userTransports><transport_id>fleet_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <participant profile_name="radio">
      <rtps>
        <userTransports><transport_id>fleet_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- ===== plan: RELIABLE + TRANSIENT_LOCAL, the last plan per vehicle (late joiners) ===== -->
    <data_writer profile_name="plan">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>300</max_samples><max_instances>300</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="plan">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>300</max_samples><max_instances>300</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== lockstep: sim ticks, vehicle commands, obstacles. BEST_EFFORT + VOLATILE: a
         reliable writer wakes its event thread on every write (heartbeat timer) and its readers
         answer with ACKNACKs, which tripled the context switches per tick and halved the lockstep
         real-time factor. Loss is repaired by the lockstep protocol itself: the simulator writes
         an unanswered tick again, a vehicle answers a repeated tick with the command it already
         computed (mp_lockstep_loss). 16 samples per key ===== -->
    <data_writer profile_name="lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== coordination: the lossy vehicle-to-vehicle network (BEST_EFFORT). The readers
         listen on one multicast group, so a vehicle sends each state once, not once per
         neighbour (the reader then filters by neighbour itself: Fast DDS filters on the writer
         side only for unicast readers). Remove the multicastLocatorList for unicast with
         writer-side filtering. ===== -->
    <data_writer profile_name="coordination">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="coordination">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <multicastLocatorList>
        <locator><udpv4><address>239.255.0.2</address><port>0</port></udpv4></locator>
      </multicastLocatorList>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== record: truth, status, replans. RELIABLE, KEEP_ALL: the recorder loses nothing;
         limits, not allocations (max_samples covers max_instances x per instance) ===== -->
    <data_writer profile_name="record">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>10240000</max_samples><max_instances>512</max_instances><max_samples_per_instance>20000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>5</sec><nanosec>0</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="record">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>10240000</max_samples><max_instances>512</max_instances><max_samples_per_instance>20000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== command: fault commands and events. RELIABLE + TRANSIENT_LOCAL, KEEP_ALL: a reader
         that matches a writer late still gets every sample it wrote ===== -->
    <data_writer profile_name="command">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="command">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== profile set "shm" (FLEET_DDS_PROFILE=shm, or FLEET_TRANSPORT=shm): the built-in
         transports (shared memory preferred, UDPv4) for every participant but the radio, for
         runs where no process is killed. Data-sharing stays off: with the best-effort lockstep
         topics it crashed the simulator once in a clean-clone CI run (segfault at start) ===== -->
    <participant profile_name="shm.participant">
      <rtps>
        <useBuiltinTransports>true</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="shm.lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="shm.lockstep">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>4800</max_samples><max_instances>300</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== profile set "ros2" (FLEET_DDS_PROFILE=ros2, run_mission.sh dds-profile ros2, or a mission's
         dds: {profile: ros2}): the fleet as it is, and every writer also publishes each sample under
         ROS 2 names (rt/<topic>, fleet_msgs::msg::dds_::<Type>_, no key) in the default partition,
         where stock ROS 2 tools read (docs/ros2.md). A set NAME publishes so when it has the profile
         NAME.ros2_writer. RELIABLE, so readers of ROS 2's default QoS (RELIABLE) and of sensor-data QoS
         (BEST_EFFORT) both match; KEEP_LAST 10 (ROS 2's default depth), so a slow ROS 2 reader never
         blocks the fleet: it loses the oldest samples instead; TRANSIENT_LOCAL, so a late rosbag2 or
         `ros2 topic echo` asking for it still gets the last plans and events ===== -->
    <data_writer profile_name="ros2.ros2_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
  </profiles>
</dds>

<?xml version="1.0" encoding="UTF-8"?>
<!--
  Vehicle @ID@ (both its participants, the main one and its radio): writes its own commands,
  status, events, replans and coordination state, in its own partition only; reads its trajectory,
  the clock, fault commands, the other vehicles' coordination states and tasks (fleet/task).
  The task reader subscribes in partition "*" (every partition, so that with security off it can
  answer a task from another role with a refusal). Fast DDS 2.9 matches each partition of the
  endpoint, as a string, against the rule's partitions as patterns (fnmatch(rule, endpoint)): a
  rule naming "ground" does not match the reader's "*", so the rule names "*", what the reader
  uses. Reading everywhere lets nobody write a task: a writer of fleet/task needs its own
  permission to publish it, and only the ground identity's (ground.xml) grants it.
  Template: scripts/make_fleet_pki.sh replaces the at-sign placeholders (SUBJECT: the
  certificate's subject as openssl -nameopt RFC2253 prints it; NAME; ID; NOT_BEFORE, NOT_AFTER;
  PARTITION: the partition this identity writes in, its own name) and signs the result with
  the fleet's CA (permissions.p7s).
  Fast DDS checks a topic against the first allow_rule that names it, and that rule's partitions
  against every partition of the endpoint: each rule below holds one set of partitions.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="@NAME@">
      <subject_name>@SUBJECT@</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics><topic>fleet/vehicle_command</topic><topic>fleet/vehicle_status</topic><topic>fleet/event</topic><topic>fleet/replan</topic><topic>fleet/coordination</topic></topics>
          <partitions><partition>@PARTITION@</partition><partition>@PARTITION@@*</partition></partitions>
        </publish>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/trajectory</topic></topics>
          <partitions><partition>planner</partition><partition>planner@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/sim_tick</topic></topics>
          <partitions><partition>sim</partition><partition>sim@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/fault</topic></topics>
          <partitions><partition>fault_tool</partition><partition>fault_tool@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/coordination</topic></topics>
          <partitions><partition>vehicle_*</partition><partition>vehicle_*@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/task</topic></topics>
          <partitions><partition>*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>

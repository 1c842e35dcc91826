<?xml version="1.0" encoding="UTF-8"?>
<!--
  The recorder: reads; writes only its own events (recorder_ready).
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
          <topics><topic>fleet/event</topic></topics>
          <partitions><partition>@PARTITION@</partition><partition>@PARTITION@@*</partition></partitions>
        </publish>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/sim_truth</topic></topics>
          <partitions><partition>sim</partition><partition>sim@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/event</topic></topics>
          <partitions><partition>planner</partition><partition>planner@*</partition><partition>sim</partition><partition>sim@*</partition><partition>recorder</partition><partition>recorder@*</partition><partition>fault_tool</partition><partition>fault_tool@*</partition><partition>ground</partition><partition>ground@*</partition><partition>vehicle_*</partition><partition>vehicle_*@*</partition></partitions>
        </subscribe>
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
          <topics><topic>fleet/replan</topic></topics>
          <partitions><partition>vehicle_*</partition><partition>vehicle_*@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>

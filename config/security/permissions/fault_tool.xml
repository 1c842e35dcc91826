<?xml version="1.0" encoding="UTF-8"?>
<!--
  The fault tool (fleet_fault, scripts/inject_fault.sh): writes fault commands and its events
  only; reads the vehicles' events (each vehicle acknowledges a fault command it applied).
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
          <topics><topic>fleet/fault</topic><topic>fleet/event</topic></topics>
          <partitions><partition>@PARTITION@</partition><partition>@PARTITION@@*</partition></partitions>
        </publish>
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe>
          <topics><topic>fleet/event</topic></topics>
          <partitions><partition>vehicle_*</partition><partition>vehicle_*@*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>

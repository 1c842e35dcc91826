<?xml version="1.0" encoding="UTF-8"?>
<!--
  DDS-Security governance of a fleet's domains (builtin.Access-Permissions). scripts/make_fleet_pki.sh
  signs a copy with the fleet's CA (governance.p7s); every process loads that signed copy.

  Every participant authenticates (builtin.PKI-DH) and must be allowed to join (its permissions);
  discovery and liveliness are encrypted; on every topic of the fleet (topic_expression *) the
  access control checks who may write and read, and the samples and their submessages are
  encrypted (builtin.AES-GCM-GMAC). Fast DDS 2.9.1 ignores allow_unauthenticated_participants
  (it is implemented from 2.11): the recorder and the tools need credentials too.
  The whole RTPS message is not protected again (rtps_protection_kind NONE): every submessage
  that carries fleet data already is.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_domain_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>

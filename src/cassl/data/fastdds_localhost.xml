<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile for a graph on one machine: shared memory for large messages (camera images),
     UDP on the loopback interface only for discovery and small messages. Nothing leaves the machine.
     For a graph split across hosts, cassl.ros_env.HostLink puts the host's address on the link in place of
     the loopback, and a larger initial-peers range where the comment below is. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>cassl_shm</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>cassl_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <!-- peers -->
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="cassl_localhost" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>cassl_shm</transport_id>
        <transport_id>cassl_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>

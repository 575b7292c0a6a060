<?xml version="1.0" encoding="UTF-8"?>
<!--
  firefleet profile for fault injection on one host: UDPv4 on 127.0.0.1 only, and NO shared
  memory, so that every RTPS message goes through a socket and therefore through the fault
  transport (runtime/dds/fault_transport.h, `- -faults` / FIREFLEET_FAULTS) and through any
  nftables rule. (The fault transport chained on Fast DDS 2.9's SHM transport does not discover:
  SHM is recognised by its descriptor type, so it is refused there.)
  Discovery by unicast to the initial peer 127.0.0.1, participant ids 0..159 (no multicast on
  loopback). Run it inside a private network namespace (`unshare -n`, `ip link set lo up`).
  The participant profile has the default name so that every process picks it up from
  FIREFLEET_DDS_PROFILE alone.
  Reliable writers and readers repair losses fast (default profiles below): a 50 ms heartbeat
  instead of Fast DDS's 3 s, so that a lost command costs a fraction of a step, not seconds.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>firefleet_udp_loopback_only</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>160</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="firefleet_local" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>firefleet_udp_loopback_only</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <leaseDuration>
              <sec>6</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period>
                <nanosec>200000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <mutation_tries>1000</mutation_tries>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="firefleet_faults_writer" is_default_profile="true">
      <times>
        <initialHeartbeatDelay>
          <nanosec>5000000</nanosec>
        </initialHeartbeatDelay>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
        <nackResponseDelay>
          <nanosec>2000000</nanosec>
        </nackResponseDelay>
      </times>
    </data_writer>

    <data_reader profile_name="firefleet_faults_reader" is_default_profile="true">
      <times>
        <initialAcknackDelay>
          <nanosec>2000000</nanosec>
        </initialAcknackDelay>
        <heartbeatResponseDelay>
          <nanosec>2000000</nanosec>
        </heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>

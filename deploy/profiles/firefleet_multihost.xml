<?xml version="1.0" encoding="UTF-8"?>
<!--
  TEMPLATE: firefleet over a real robot network (one process per host), to be edited before use.
  Nothing loads this file unless told to: the binaries default to firefleet_local.xml, which
  keeps every packet on the host. Installed as /usr/share/firefleet/profiles/firefleet_multihost.xml
  by firefleet-common; docs/deployment.md ("A robot network") has the steps.

  How it is meant to run:
  - One Discovery Server on the ground host, started before the nodes:
        fastdds discovery -i 0 -l 192.0.2.1 -p 11811
    (-i 0 gives the server the GUID prefix written below; -l is the ground host's address on
    the robot network.) Discovery then costs O(participants), not O(participants^2) multicast
    announcements over a radio link, and it needs no multicast at all.
  - Every firefleet process (fire_server, base_station, each uav_agent, firefleet topic/record)
    is a CLIENT of that server, and sends and receives only through the robot network's
    interface: the interface allow-list below keeps it off every other NIC (Wi-Fi for the
    operator's laptop, a cellular modem, docker bridges).

  Edit, per host:
  - 192.0.2.1: the Discovery Server's address (the ground host), port 11811.
  - 192.0.2.21: THIS host's address on the robot network (a different value on every host).
  The 192.0.2.x addresses are TEST-NET-1 (RFC 5737), reserved for documentation: as shipped the
  template reaches nobody. Then select it, e.g. in /etc/firefleet/uav_agent.env:
        FIREFLEET_DDS_PROFILE=/etc/firefleet/firefleet_multihost.xml
        FIREFLEET_PROFILE_NAME=firefleet_multihost
  or give the same two to a binary's profile and profile-name options.

  Why UDP only, no shared memory: processes on different hosts cannot share memory anyway, and
  Fast DDS 2.9's shared-memory transport is not safe against kill -9 (see firefleet_local.xml).
  Leases as in firefleet_local.xml (30 s, announced every 3 s): firefleet's own timeouts notice
  a silent agent, station or server within seconds.
  For DDS Security on such a network, docs/security.md: the secure participants take their
  transports from the profile given here as well.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>firefleet_robot_net</transport_id>
        <type>UDPv4</type>
        <!-- The interface allow-list: only the robot network's interface (THIS host's address). -->
        <interfaceWhiteList>
          <address>192.0.2.21</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="firefleet_multihost">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>firefleet_robot_net</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The prefix of `fastdds discovery -i 0`. -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <!-- The Discovery Server (the ground host). -->
                      <address>192.0.2.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration>
              <sec>30</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>3</sec>
            </leaseAnnouncement>
          </discovery_config>
          <mutation_tries>1000</mutation_tries>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>

// The multi-host profile template (deploy/profiles/firefleet_multihost.xml), read by Fast DDS's
// own XML parser and nothing more: no participant is created, so not one packet is sent. It
// must parse, be a Discovery Server client of the locator it documents, send through the one
// allowed interface only, and never be what a binary picks up by default.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

const std::string kTemplate = FIREFLEET_SOURCE_ROOT "/deploy/profiles/firefleet_multihost.xml";

TEST(MultihostTemplate, IsADiscoveryServerClientOnOneInterface) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(kTemplate), ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("firefleet_multihost", qos),
            ReturnCode_t::RETCODE_OK);

  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1u);
  const auto& server = discovery.m_DiscoveryServers.front();
  ASSERT_EQ(server.metatrafficUnicastLocatorList.size(), 1u);
  const auto& locator = *server.metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::ip_to_string(locator), "192.0.2.1");
  EXPECT_EQ(locator.port, 11811u);

  // UDPv4 only, through the allow-listed interface only; no built-in transports.
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports.front());
  ASSERT_NE(udp, nullptr) << "the template's transport is not UDPv4";
  ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
  EXPECT_EQ(udp->interfaceWhiteList.front(), "192.0.2.21");

  // Not a default: the profile the binaries select by name is not in it, and it does not make
  // itself the default participant profile.
  EXPECT_NE(factory->get_participant_qos_from_profile("firefleet_local", qos),
            ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos plain;
  factory->get_default_participant_qos(plain);
  EXPECT_NE(plain.wire_protocol().builtin.discovery_config.discoveryProtocol,
            eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
}

}  // namespace

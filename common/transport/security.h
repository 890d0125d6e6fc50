// Participant properties: neutral placeholders for the physical-data
// properties Debian's Fast DDS announces in plaintext discovery, and the DDS
// Security plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) from a
// directory written by deploy/security/make-pki.
#pragma once

#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace holdfast::transport {

// fastdds.physical_data.host, .user and .process set to "redacted" (they
// would otherwise carry the host name, user and process, even under DDS
// Security; toolchain-notes.md).
void applyPrivacyProperties(eprosima::fastdds::dds::DomainParticipantQos* qos);

// DIR/ca/identity_ca.pem, DIR/ca/permissions_ca.pem, DIR/governance.p7s,
// DIR/<identity>/{cert.pem,key.pem,permissions.p7s}. Throws TransportError
// naming the missing file.
void applySecurity(eprosima::fastdds::dds::DomainParticipantQos* qos, const std::string& dir,
                   const std::string& identity);

}  // namespace holdfast::transport

#include "common/transport/security.h"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <filesystem>

#include "common/transport/transport.h"

namespace holdfast::transport {

namespace {

void setProperty(eprosima::fastdds::dds::DomainParticipantQos* qos, const std::string& name, const std::string& value) {
  for (auto& p : qos->properties().properties()) {
    if (p.name() == name) {
      p.value() = value;
      return;
    }
  }
  qos->properties().properties().emplace_back(name, value);
}

std::string fileUri(const std::string& path) {
  if (!std::filesystem::exists(path)) throw TransportError("DDS Security: missing file " + path);
  // Fast DDS 2.9 takes "file://" followed by the path ("file:" alone is an
  // "Unsupported URI format"), so an absolute path gives file:///...
  return "file://" + std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

void applyPrivacyProperties(eprosima::fastdds::dds::DomainParticipantQos* qos) {
  setProperty(qos, "fastdds.physical_data.host", "redacted");
  setProperty(qos, "fastdds.physical_data.user", "redacted");
  setProperty(qos, "fastdds.physical_data.process", "redacted");
}

void applySecurity(eprosima::fastdds::dds::DomainParticipantQos* qos, const std::string& dir, const std::string& identity) {
  const std::string id = dir + "/" + identity;
  setProperty(qos, "dds.sec.auth.plugin", "builtin.PKI-DH");
  setProperty(qos, "dds.sec.auth.builtin.PKI-DH.identity_ca", fileUri(dir + "/ca/identity_ca.pem"));
  setProperty(qos, "dds.sec.auth.builtin.PKI-DH.identity_certificate", fileUri(id + "/cert.pem"));
  setProperty(qos, "dds.sec.auth.builtin.PKI-DH.private_key", fileUri(id + "/key.pem"));
  setProperty(qos, "dds.sec.access.plugin", "builtin.Access-Permissions");
  setProperty(qos, "dds.sec.access.builtin.Access-Permissions.permissions_ca", fileUri(dir + "/ca/permissions_ca.pem"));
  setProperty(qos, "dds.sec.access.builtin.Access-Permissions.governance", fileUri(dir + "/governance.p7s"));
  setProperty(qos, "dds.sec.access.builtin.Access-Permissions.permissions", fileUri(id + "/permissions.p7s"));
  setProperty(qos, "dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace holdfast::transport

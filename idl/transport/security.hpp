#pragma once
/// DDS-Security credentials of a participant: builtin.PKI-DH (authentication), builtin.Access-
/// Permissions (access control: governance and permissions documents signed by the permissions
/// CA), builtin.AES-GCM-GMAC (encryption). scripts/make_fleet_pki.sh makes a fleet's PKI; its
/// layout is DIR/ca.pem, DIR/governance.p7s and DIR/NAME/{cert.pem,key.pem,permissions.p7s} for
/// every identity NAME (planner, sim, recorder, fault_tool, vehicle_<id>).
///
/// Security is on when FLEET_SECURITY_DIR names a PKI directory (scripts/run_mission.sh --secure
/// DIR sets it for every process it starts), or, without the variable, when the mission file
/// names one (security: {pki: DIR}). Every file is checked before Fast DDS sees it: a missing or
/// bad one stops the process with a message naming the file.

#include <filesystem>
#include <optional>
#include <string>

#include <fastdds/rtps/attributes/PropertyPolicy.h>

namespace fleet::dds_edge {

/// The six files of one participant's DDS-Security configuration.
struct Credentials {
  std::filesystem::path identity_ca;     ///< CA that signed every participant's certificate
  std::filesystem::path certificate;     ///< this participant's identity (PEM X.509)
  std::filesystem::path private_key;     ///< its private key (PEM, unencrypted)
  std::filesystem::path permissions_ca;  ///< CA that signed the governance and permissions documents
  std::filesystem::path governance;      ///< S/MIME-signed governance document
  std::filesystem::path permissions;     ///< S/MIME-signed permissions document (grants this identity)
};

/// The environment variable naming the PKI directory.
inline constexpr const char* kSecurityDirEnv = "FLEET_SECURITY_DIR";

/// The credentials of identity `name` in the PKI directory `pki` (make_fleet_pki.sh's layout).
Credentials CredentialsIn(const std::filesystem::path& pki, const std::string& name);

/// The PKI directory: $FLEET_SECURITY_DIR when set and not empty, else `fallback` (a mission's
/// security.pki), else nullopt (security off).
std::optional<std::filesystem::path> ResolvePkiDir(const std::optional<std::filesystem::path>& fallback);

/// Checks every file before Fast DDS reads it: it exists and is readable; the CAs and the
/// certificate are PEM X.509 certificates, the certificate is signed by the identity CA and valid
/// now; the key is an unencrypted PEM private key that belongs to the certificate; the governance
/// and permissions documents are S/MIME signed by the permissions CA, and the permissions grant
/// the certificate's subject. Throws DdsError naming the file and what is wrong with it.
/// Returns the certificate's subject (RFC 2253).
std::string CheckCredentials(const Credentials& credentials);

/// The dds.sec.* properties of the three builtin plugins for these files (file:// + absolute path).
void AddSecurityProperties(const Credentials& credentials, eprosima::fastrtps::rtps::PropertyPolicy& policy);

}  // namespace fleet::dds_edge

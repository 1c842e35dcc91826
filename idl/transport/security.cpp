#include "idl/transport/security.hpp"

#include <cstdlib>
#include <fstream>
#include <memory>
#include <system_error>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include "idl/transport/dds_error.hpp"

namespace fleet::dds_edge {

namespace fs = std::filesystem;

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
void FreeBio(BIO* b) { BIO_free_all(b); }
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, FreeBio>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

std::string OpenSslError() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "no detail";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

[[noreturn]] void Fail(const char* what, const fs::path& file, const std::string& why) {
  throw DdsError(std::string("DDS-Security: ") + what + " " + file.string() + ": " + why);
}

BioPtr Open(const char* what, const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) Fail(what, file, "no such file");
  if (!fs::is_regular_file(file, ec)) Fail(what, file, "not a regular file");
  if (!std::ifstream(file).good()) Fail(what, file, "cannot be read");
  BioPtr bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) Fail(what, file, "cannot be read (" + OpenSslError() + ")");
  return bio;
}

X509Ptr ReadCertificate(const char* what, const fs::path& file) {
  BioPtr bio = Open(what, file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail(what, file, "not a PEM X.509 certificate (" + OpenSslError() + ")");
  return cert;
}

int NoPassphrase(char*, int, int, void*) { return 0; }  // an encrypted key fails instead of prompting

std::string Subject(X509* cert) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

StorePtr StoreOf(X509* ca) {
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) throw DdsError("DDS-Security: OpenSSL: " + OpenSslError());
  return store;
}

/// The signed content of an S/MIME document, verified against `ca`.
std::string VerifiedDocument(const char* what, const fs::path& file, X509* ca, const fs::path& ca_file) {
  BioPtr bio = Open(what, file);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) Fail(what, file, "not an S/MIME signed document (" + OpenSslError() + ")");
  StorePtr store = StoreOf(ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    Fail(what, file, "its signature does not verify against the permissions CA " + ca_file.string() + " (" +
                         OpenSslError() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

bool Grants(const std::string& permissions, const std::string& subject) {
  const std::string open = "<subject_name>", close = "</subject_name>";
  for (std::size_t at = permissions.find(open); at != std::string::npos; at = permissions.find(open, at + 1)) {
    const std::size_t begin = at + open.size();
    const std::size_t end = permissions.find(close, begin);
    if (end == std::string::npos) break;
    if (Trim(permissions.substr(begin, end - begin)) == subject) return true;
  }
  return false;
}

std::string FileUri(const fs::path& file) { return "file://" + fs::absolute(file).lexically_normal().string(); }

}  // namespace

Credentials CredentialsIn(const fs::path& pki, const std::string& name) {
  Credentials c;
  c.identity_ca = pki / "ca.pem";
  c.permissions_ca = pki / "ca.pem";
  c.governance = pki / "governance.p7s";
  c.certificate = pki / name / "cert.pem";
  c.private_key = pki / name / "key.pem";
  c.permissions = pki / name / "permissions.p7s";
  return c;
}

std::optional<fs::path> ResolvePkiDir(const std::optional<fs::path>& fallback) {
  if (const char* env = std::getenv(kSecurityDirEnv); env != nullptr && *env != '\0') return fs::path(env);
  return fallback;
}

std::string CheckCredentials(const Credentials& c) {
  ERR_clear_error();
  X509Ptr identity_ca = ReadCertificate("identity CA", c.identity_ca);
  X509Ptr cert = ReadCertificate("identity certificate", c.certificate);
  {
    StorePtr store = StoreOf(identity_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
      throw DdsError("DDS-Security: OpenSSL: " + OpenSslError());
    }
    if (X509_verify_cert(ctx.get()) != 1) {
      Fail("identity certificate", c.certificate,
           std::string("does not verify against the identity CA ") + c.identity_ca.string() + " (" +
               X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
    }
  }
  {
    BioPtr bio = Open("private key", c.private_key);
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, NoPassphrase, nullptr));
    if (!key) Fail("private key", c.private_key, "not an unencrypted PEM private key (" + OpenSslError() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      Fail("private key", c.private_key, "does not belong to the certificate " + c.certificate.string());
    }
  }
  X509Ptr permissions_ca = ReadCertificate("permissions CA", c.permissions_ca);
  VerifiedDocument("governance", c.governance, permissions_ca.get(), c.permissions_ca);
  const std::string permissions = VerifiedDocument("permissions", c.permissions, permissions_ca.get(), c.permissions_ca);
  const std::string subject = Subject(cert.get());
  if (!Grants(permissions, subject)) {
    Fail("permissions", c.permissions, "grants nothing to " + subject + ", the subject of " + c.certificate.string());
  }
  return subject;
}

void AddSecurityProperties(const Credentials& c, eprosima::fastrtps::rtps::PropertyPolicy& policy) {
  auto& p = policy.properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", FileUri(c.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", FileUri(c.certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", FileUri(c.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", FileUri(c.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", FileUri(c.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", FileUri(c.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace fleet::dds_edge

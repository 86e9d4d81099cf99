#include "common/dds/security.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>

namespace flotilla::dds {
namespace {

template <typename T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;

std::string Absolute(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  char* cwd = getcwd(nullptr, 0);
  std::string out = cwd == nullptr ? path : std::string(cwd) + "/" + path;
  std::free(cwd);
  return out;
}

// One PEM object from `path` with `read` (PEM_read_bio_X509, PEM_read_bio_PrivateKey), or
// an error naming the file and `what` it should have held.
template <typename Ptr, typename Read>
Result<Ptr> ReadPem(const std::string& path, Read read, const std::string& what) {
  BioPtr bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) return Status::Io(path + ": cannot be read");
  Ptr p(read(bio.get(), nullptr, nullptr, nullptr));
  if (!p) return Status::BadInput(path + ": not " + what);
  return p;
}

Result<X509Ptr> ReadCertificate(const std::string& path) {
  return ReadPem<X509Ptr>(path, PEM_read_bio_X509, "a PEM certificate");
}

Result<KeyPtr> ReadKey(const std::string& path) {
  return ReadPem<KeyPtr>(path, PEM_read_bio_PrivateKey,
                         "a PEM private key (or one with a password)");
}

// ok when `cert` chains to `ca` and is valid now; otherwise the verifier's reason.
Status Verify(X509* cert, X509* ca, const std::string& cert_path, const std::string& ca_path) {
  StorePtr store(X509_STORE_new());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1) {
    return Status::Error("OpenSSL could not set up certificate verification");
  }
  if (X509_verify_cert(ctx.get()) == 1) return Status::Ok();
  const int err = X509_STORE_CTX_get_error(ctx.get());
  std::string why = X509_verify_cert_error_string(err);
  if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY ||
      err == X509_V_ERR_CERT_SIGNATURE_FAILURE || err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT) {
    why = "not signed by " + ca_path + " (" + why + ")";
  }
  return Status::BadInput(cert_path + ": " + why);
}

}  // namespace

Result<SecurityIdentity> LoadSecurityIdentity(const std::string& dir, const std::string& role) {
  if (role != "learner" && role != "actor" && role != "monitor") {
    return Status::BadInput("security role '" + role + "' is none of learner, actor, monitor");
  }
  SecurityIdentity id;
  id.dir = Absolute(dir);
  id.role = role;
  const std::string base = id.dir + "/";
  id.ca = base + "ca.pem";
  id.governance = base + "governance.p7s";
  id.cert = base + role + ".cert.pem";
  id.key = base + role + ".key.pem";
  id.permissions = base + role + ".permissions.p7s";
  for (const std::string* f : {&id.ca, &id.governance, &id.cert, &id.key, &id.permissions}) {
    if (access(f->c_str(), R_OK) != 0) {
      return Status::Io(*f +
                        ": missing or unreadable (make the directory with "
                        "deploy/security/make-certs.sh DIR)");
    }
  }
  auto ca = ReadCertificate(id.ca);
  if (!ca.ok()) return ca.status();
  auto cert = ReadCertificate(id.cert);
  if (!cert.ok()) return cert.status();
  auto key = ReadKey(id.key);
  if (!key.ok()) return key.status();
  if (Status s = Verify(cert.value().get(), ca.value().get(), id.cert, id.ca); !s.ok()) return s;
  if (X509_check_private_key(cert.value().get(), key.value().get()) != 1) {
    ERR_clear_error();
    return Status::BadInput(id.key + ": does not belong to " + id.cert);
  }
  return id;
}

void AddSecurityProperties(const SecurityIdentity& id, dds_qos_t* qos) {
  auto file = [](const std::string& path) { return "file:" + path; };
  const struct {
    const char* name;
    std::string value;
  } props[] = {
      {"dds.sec.auth.library.path", "dds_security_auth"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.crypto.library.path", "dds_security_crypto"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", "dds_security_ac"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.auth.identity_ca", file(id.ca)},
      {"dds.sec.auth.identity_certificate", file(id.cert)},
      {"dds.sec.auth.private_key", file(id.key)},
      {"dds.sec.access.permissions_ca", file(id.ca)},
      {"dds.sec.access.governance", file(id.governance)},
      {"dds.sec.access.permissions", file(id.permissions)},
  };
  for (const auto& p : props) dds_qset_prop(qos, p.name, p.value.c_str());
}

}  // namespace flotilla::dds

// A participant's DDS Security files, checked before the vendor sees them: both vendors reject a
// bad file with a log line of their own (or none) and a participant that cannot be created.
// Here each refusal names the file and why, with libcrypto's own verdicts (OpenSSL 3).
#include "security_check.h"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "pkm/runtime/participant.h"

namespace pkm::runtime {
namespace {

// One deleter for every libcrypto (and stdio) handle: its own free function.
template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using FileCloser = Deleter<std::fclose>;
using X509Free = Deleter<X509_free>;
using KeyFree = Deleter<EVP_PKEY_free>;
using StoreFree = Deleter<X509_STORE_free>;
using StoreCtxFree = Deleter<X509_STORE_CTX_free>;
using BioFree = Deleter<BIO_free>;
using Pkcs7Free = Deleter<PKCS7_free>;

[[noreturn]] void refuse(const std::string& who, const std::string& file, const std::string& why) {
  throw RuntimeError(who + "DDS Security: " + file + ": " + why);
}

std::unique_ptr<std::FILE, FileCloser> open(const std::string& who, const std::string& file) {
  if (!std::filesystem::exists(file))
    refuse(who, file, "no such file (`pkmctl security init GRAPH --out DIR` makes it)");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "r"));
  if (!f) refuse(who, file, "cannot be read");
  return f;
}

std::unique_ptr<X509, X509Free> certificate(const std::string& who, const std::string& file) {
  auto f = open(who, file);
  std::unique_ptr<X509, X509Free> x(PEM_read_X509(f.get(), nullptr, nullptr, nullptr));
  if (!x) refuse(who, file, "not a PEM certificate");
  return x;
}

std::string time_text(const ASN1_TIME* t) {
  std::unique_ptr<BIO, BioFree> b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::unique_ptr<X509_STORE, StoreFree> store_of(X509* ca) {
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

// A signed document (S/MIME, as `openssl smime -sign` writes it) whose signer chains to `ca`.
void check_signed(const std::string& who, const std::string& file, X509* ca,
                  const std::string& ca_file) {
  (void)open(who, file);
  std::unique_ptr<BIO, BioFree> in(BIO_new_file(file.c_str(), "r"));
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(in.get(), &content));
  std::unique_ptr<BIO, BioFree> content_owner(content);
  if (!p7) refuse(who, file, "not an S/MIME signed document");
  auto store = store_of(ca);
  std::unique_ptr<BIO, BioFree> out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    char reason[256];
    ERR_error_string_n(ERR_get_error(), reason, sizeof reason);
    refuse(who, file, "its signature does not verify against " + ca_file + " (" + reason + ")");
  }
}

}  // namespace

void check_security_files(const SecurityFiles& s, const std::string& who) {
  ERR_clear_error();
  const auto identity_ca = certificate(who, s.identity_ca);
  const auto permissions_ca = certificate(who, s.permissions_ca);
  const auto cert = certificate(who, s.certificate);
  // Time first: a clear "expired on …" rather than a chain error.
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0)
    refuse(who, s.certificate, "expired on " + time_text(X509_get0_notAfter(cert.get())));
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0)
    refuse(who, s.certificate, "not valid before " + time_text(X509_get0_notBefore(cert.get())));
  if (X509_cmp_current_time(X509_get0_notAfter(identity_ca.get())) < 0)
    refuse(who, s.identity_ca, "expired on " + time_text(X509_get0_notAfter(identity_ca.get())));
  {
    auto store = store_of(identity_ca.get());
    std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      refuse(who, s.certificate,
             std::string("not issued by ") + s.identity_ca + " (" +
                 X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
  }
  {
    auto f = open(who, s.private_key);
    std::unique_ptr<EVP_PKEY, KeyFree> key(PEM_read_PrivateKey(f.get(), nullptr, nullptr, nullptr));
    if (!key) refuse(who, s.private_key, "not a PEM private key");
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      refuse(who, s.private_key, "is not the key of " + s.certificate);
  }
  check_signed(who, s.governance, permissions_ca.get(), s.permissions_ca);
  check_signed(who, s.permissions, permissions_ca.get(), s.permissions_ca);
  ERR_clear_error();
}

std::uint64_t identity_participant_key(const std::string& certificate_file,
                                       const std::string& who) {
  const auto cert = certificate(who, certificate_file);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (!X509_NAME_digest(X509_get_subject_name(cert.get()), EVP_sha256(), md, &length) || length < 6)
    refuse(who, certificate_file, "cannot hash its subject name");
  std::uint64_t key = 0x80u | (md[0] >> 1);  // bit 1, then the hash's first 47 bits
  for (int i = 1; i < 6; ++i) key = (key << 8) | ((md[i - 1] << 7 | md[i] >> 1) & 0xffu);
  return key;
}

}  // namespace pkm::runtime

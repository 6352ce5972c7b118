#pragma once
// Checks a participant's DDS Security files (security_check.cc); throws RuntimeError naming the
// file and why: missing, unreadable, not PEM, expired or not yet valid, not issued by the identity
// CA, a key that is not the certificate's, a document not signed by the permissions CA.
#include <string>

namespace pkm::runtime {

struct SecurityFiles;

/// `who`: the message prefix ("node N: ").
void check_security_files(const SecurityFiles& files, const std::string& who);

}  // namespace pkm::runtime

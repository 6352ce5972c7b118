// pkmctl security init GRAPH --out DIR [--days N] [--encrypt-loop]: the cell's PKI and DDS Security
// documents.
// Two certificate authorities — identities and permissions, never one for both (a shared CA lets
// a permissions document pass as an identity: CVE-2023-24010) —, one key and certificate per
// node and for the operator (pkmctl), the governance (deploy/security.h) and each identity's
// permissions signed by the permissions CA (S/MIME). Every key, certificate and signature is
// made by the openssl tool, run without a shell; nothing cryptographic is done here.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/deploy/security.h"
#include "pkm/runtime/participant.h"

extern char** environ;

namespace pkmctl {
namespace {

namespace fs = std::filesystem;

// Runs `openssl args…` (stdout and stderr to DIR/openssl.log); throws naming the step.
void openssl(const fs::path& log, const std::vector<std::string>& args, const std::string& step) {
  std::vector<char*> argv;
  std::string tool = "openssl";
  argv.push_back(tool.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, "openssl", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    throw std::runtime_error(step + ": cannot run openssl (" + std::strerror(spawned) +
                             "; install the openssl package)");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(step + ": openssl failed (see " + log.string() + ")");
}

// DDS Security's time format, UTC.
std::string dds_time(std::chrono::system_clock::time_point t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// An EC P-256 key (both vendors' builtin authentication takes ECDSA-SHA256).
void make_key(const fs::path& log, const fs::path& key, const std::string& step) {
  openssl(log,
          {"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-out",
           key.string()},
          step);
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
}

// `usage`: the identity CA only issues certificates; the permissions CA also signs the
// documents (S/MIME verification wants digitalSignature on the signer).
void make_ca(const fs::path& log, const fs::path& dir, const std::string& name,
             const std::string& subject, int days, const std::string& usage) {
  make_key(log, dir / (name + "_ca.key"), name + " CA key");
  openssl(
      log,
      {"req", "-x509", "-new", "-key", (dir / (name + "_ca.key")).string(), "-sha256", "-days",
       std::to_string(days), "-subj", "/" + subject, "-addext", "basicConstraints=critical,CA:TRUE",
       "-addext", "keyUsage=critical," + usage, "-out", (dir / (name + "_ca.pem")).string()},
      name + " CA certificate");
}

// `xml` signed by the permissions CA into `p7s` (S/MIME, as DDS Security reads it).
void sign(const fs::path& log, const fs::path& dir, const fs::path& xml, const fs::path& p7s,
          const std::string& step) {
  openssl(log,
          {"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer",
           (dir / "permissions_ca.pem").string(), "-inkey", (dir / "permissions_ca.key").string()},
          step);
}

struct SecurityOptions {
  std::string file, out;
  int days = 365;
  bool encrypt_loop = false;
};

SecurityOptions parse_security_options(const std::vector<std::string_view>& args) {
  if (args.empty() || args[0] != "init")
    throw pkm::config::ConfigError(
        "security takes 'init GRAPH --out DIR [--days N] [--encrypt-loop]' (see pkmctl security "
        "--help)");
  SecurityOptions o;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--out") {
      o.out = value();
    } else if (a == "--encrypt-loop") {
      o.encrypt_loop = true;
    } else if (a == "--days") {
      const std::string v = value();
      char* end = nullptr;
      const long d = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || d < 1 || d > 36500)
        throw pkm::config::ConfigError("--days must be a number of days from 1 to 36500, not '" +
                                       v + "'");
      o.days = static_cast<int>(d);
    } else if (!a.empty() && a[0] != '-' && o.file.empty()) {
      o.file = a;
    } else {
      throw pkm::config::ConfigError("unexpected argument '" + a +
                                     "' (see pkmctl security --help)");
    }
  }
  if (o.file.empty() || o.out.empty())
    throw pkm::config::ConfigError(
        "expected a GRAPH file and --out DIR (see pkmctl security --help)");
  return o;
}

// One identity of the cell: its key, its certificate from the identity CA (serial `serial`), its
// permissions signed by the permissions CA — where the nodes look for them
// (runtime::SecurityFiles::in: one layout).
void make_identity(const pkm::scenarios::Graph& graph, const pkm::deploy::TopicGrants& g,
                   const fs::path& dir, const fs::path& log, int days, unsigned long long serial,
                   const std::string& not_before, const std::string& not_after) {
  const auto files = pkm::runtime::SecurityFiles::in(dir.string(), g.identity);
  const fs::path request = fs::path(files.certificate).parent_path() / "request.csr";
  fs::create_directories(request.parent_path());
  make_key(log, files.private_key, g.identity + " key");
  openssl(log,
          {"req", "-new", "-key", files.private_key, "-subj", "/" + g.subject, "-out",
           request.string()},
          g.identity + " certificate request");
  openssl(log,
          {"x509", "-req", "-in", request.string(), "-CA", files.identity_ca, "-CAkey",
           (dir / "identity_ca.key").string(), "-set_serial", std::to_string(serial), "-sha256",
           "-days", std::to_string(days), "-out", files.certificate},
          g.identity + " certificate");
  fs::remove(request);
  const fs::path xml = fs::path(files.permissions).replace_extension(".xml");
  write(xml, pkm::deploy::permissions_xml(graph, g, not_before, not_after));
  sign(log, dir, xml, files.permissions, g.identity + " permissions signature");
}

}  // namespace

int security_command(const std::vector<std::string_view>& args) {
  const auto o = parse_security_options(args);
  const auto graph = pkm::scenarios::Graph::load(o.file);
  const fs::path dir = fs::absolute(o.out);
  if (fs::exists(dir / "identity_ca.pem"))
    throw std::runtime_error(dir.string() +
                             ": holds a PKI already (identity_ca.pem): refusing to replace it");
  fs::create_directories(dir);
  const fs::path log = dir / "openssl.log";
  const std::string cell = graph.name().empty() ? "pkm-cell" : graph.name();
  make_ca(log, dir, "identity", "CN=" + cell + " identity CA", o.days, "keyCertSign,cRLSign");
  make_ca(log, dir, "permissions", "CN=" + cell + " permissions CA", o.days,
          "keyCertSign,cRLSign,digitalSignature");
  const auto now = std::chrono::system_clock::now();
  const std::string not_before = dds_time(now - std::chrono::hours(1));  // clock skew
  const std::string not_after = dds_time(now + std::chrono::hours(24) * o.days);
  write(dir / "governance.xml", pkm::deploy::governance_xml(graph, o.encrypt_loop));
  sign(log, dir, dir / "governance.xml", dir / "governance.p7s", "governance signature");
  // A distinct serial for each certificate of the identity CA.
  auto serial = static_cast<unsigned long long>(
      std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count());
  for (const auto& g : pkm::deploy::security_grants(graph)) {
    make_identity(graph, g, dir, log, o.days, serial++, not_before, not_after);
    std::printf("  %-16s %s\n", g.identity.c_str(), g.subject.c_str());
  }
  std::printf(
      "%s: PKI for graph '%s' (domain %d), valid %d days: identity_ca.pem, permissions_ca.pem, "
      "governance.p7s, one directory per identity (cert.pem, key.pem, permissions.p7s)\n"
      "  the CAs' keys (identity_ca.key, permissions_ca.key) sign new identities: keep them off "
      "the cell's machines\n",
      dir.c_str(), cell.c_str(), graph.domain(), o.days);
  return 0;
}

}  // namespace pkmctl

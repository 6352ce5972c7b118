// pkmctl recover: the summary and indexes for a recording whose logger was killed.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "pkm/recording/mcap.h"

namespace pkmctl {

int recover_command(const std::vector<std::string_view>& args) {
  std::string in, out;
  bool json = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json")
      json = true;
    else if (args[i] == "--out" && i + 1 < args.size())
      out = std::string(args[++i]);
    else if (in.empty() && !args[i].starts_with("--"))
      in = std::string(args[i]);
    else {
      std::fprintf(stderr, "pkmctl recover: unexpected '%s' (see --help)\n",
                   std::string(args[i]).c_str());
      return 2;
    }
  }
  if (in.empty()) {
    std::fprintf(stderr, "pkmctl recover: expected a recording FILE.mcap (see --help)\n");
    return 2;
  }
  if (out.empty()) out = in;
  const auto r = pkm::recording::recover(in, out);  // throws: pkmctl prints why, exit 1
  const auto check = pkm::recording::check_index(out);
  if (json) {
    std::printf("%s\n", nlohmann::json{{"file", out},
                                       {"was_complete", r.was_complete},
                                       {"messages", r.messages},
                                       {"chunks", r.chunks},
                                       {"dropped_bytes", r.dropped_bytes},
                                       {"indexed", check.ok},
                                       {"error", check.error}}
                            .dump()
                            .c_str());
  } else if (r.was_complete) {
    std::printf("%s: already complete and indexed (%llu messages)%s\n", out.c_str(),
                static_cast<unsigned long long>(r.messages), out == in ? "" : ": copied");
  } else {
    std::printf(
        "%s: %llu messages in %llu chunks, indexed; %llu bytes of a record cut off "
        "dropped\n",
        out.c_str(), static_cast<unsigned long long>(r.messages),
        static_cast<unsigned long long>(r.chunks),
        static_cast<unsigned long long>(r.dropped_bytes));
  }
  if (!check.ok) std::fprintf(stderr, "pkmctl recover: %s: %s\n", out.c_str(), check.error.c_str());
  return check.ok ? 0 : 1;
}

}  // namespace pkmctl

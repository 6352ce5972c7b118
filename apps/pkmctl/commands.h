#pragma once
// pkmctl subcommands; each returns the process exit code (0 ok, 1 failure, 2 usage error).
#include <string_view>
#include <vector>

namespace pkmctl {
int robots_command(bool json);
int robot_check_command(std::string_view file, bool json);
int robot_export_command(std::string_view name);
int sim_command(const std::vector<std::string_view>& args);
int launch_command(const std::vector<std::string_view>& args);
int status_command(const std::vector<std::string_view>& args);
int stop_command(const std::vector<std::string_view>& args);
int reset_command(const std::vector<std::string_view>& args);
int swap_command(const std::vector<std::string_view>& args);
int deploy_command(const std::vector<std::string_view>& args);
int security_command(const std::vector<std::string_view>& args);
int topics_command(const std::vector<std::string_view>& args);
int echo_command(const std::vector<std::string_view>& args);
int monitor_command(const std::vector<std::string_view>& args);
int move_command(const std::vector<std::string_view>& args);
int recover_command(const std::vector<std::string_view>& args);
int report_command(const std::vector<std::string_view>& args);
}  // namespace pkmctl

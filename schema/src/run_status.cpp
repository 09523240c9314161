// The bookkeeping of the runs table beside the writer (run_store.hpp): a run's status as text,
// the session that writes, the clock, and the identity texts of version 1.
#include <unistd.h>

#include <charconv>
#include <ctime>
#include <map>
#include <sstream>
#include <string>

#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/version.hpp"

namespace spinshear::schema {

std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::running:
      return "running";
    case RunStatus::interrupted:
      return "interrupted";
    case RunStatus::failed:
      return "failed";
    case RunStatus::complete:
      return "complete";
  }
  return "running";
}

RunStatus parse_run_status(std::string_view text, const std::filesystem::path& file,
                           std::string_view run_id) {
  for (RunStatus status :
       {RunStatus::running, RunStatus::interrupted, RunStatus::failed, RunStatus::complete})
    if (to_string(status) == text) return status;
  throw StoreError(file, "run " + std::string(run_id) + " has the status '" + std::string(text) +
                             "' (runs.status), which is none of running, interrupted, failed, "
                             "complete: the store is damaged or not written by spinshear");
}

std::int64_t count_runs(Store& store, RunStatus status) {
  Statement s = store.prepare("SELECT count(*) FROM runs WHERE status = ?");
  s.bind(1, to_string(status));
  s.step();
  return s.column_int(0);
}

namespace {

// A canonical text without the line of one key.
std::string without_key(const std::string& canonical, std::string_view key) {
  std::string text;
  std::istringstream lines(canonical);
  for (std::string line; std::getline(lines, line);)
    if (!(line.starts_with(key) && line.size() > key.size() && line[key.size()] == '='))
      text += line + "\n";
  return text;
}

}  // namespace

std::string without_window(const std::string& canonical) {
  return without_key(canonical, "measure_steps");
}

std::string with_books(const std::string& canonical) {
  return without_key(canonical, "collision_books");
}

Session this_session() {
  Session s;
  s.code_version = spinshear::code_version();
  char host[256] = {};
  s.host = gethostname(host, sizeof host - 1) == 0 ? host : "unknown";
  return s;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

namespace {

std::map<std::string, std::string> parse_canonical(const std::string& text) {
  std::map<std::string, std::string> p;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) p[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return p;
}

// A canonical value as a user would type it: numbers in their shortest exact form.
std::string readable(const std::string& value) {
  double number = 0;
  const char* end = value.data() + value.size();
  const auto parsed = std::from_chars(value.data(), end, number);
  if (parsed.ec != std::errc() || parsed.ptr != end) return value;
  return shortest(number);
}

}  // namespace

std::string identity_differences(const std::string& stored, const std::string& now) {
  const auto a = parse_canonical(stored), b = parse_canonical(now);
  std::map<std::string, std::pair<std::string, std::string>> diff;
  for (const auto& [key, value] : a) {
    auto it = b.find(key);
    const std::string other = it == b.end() ? "(none)" : it->second;
    if (other != value) diff[key] = {value, other};
  }
  for (const auto& [key, value] : b)
    if (!a.contains(key)) diff[key] = {"(none)", value};
  std::string text;
  int listed = 0;
  for (const auto& [key, values] : diff) {
    if (listed++ == 6) {
      text += ", ...";
      break;
    }
    if (!text.empty()) text += ", ";
    text += key + " (stored " + readable(values.first) + ", now " + readable(values.second) + ")";
  }
  return text.empty() ? "its identity hash" : text;
}

}  // namespace spinshear::schema

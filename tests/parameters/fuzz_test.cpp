// A fuzzer over the parameter registry and the campaign keys: random invalid values (wrong
// types, NaN and infinities, extremes, empty, out of range, conflicting pairs), seeded and so
// deterministic. Every case goes through the library's validator (the one simulate and the
// campaign reader share) and must be refused with a named error; a sample goes through the real
// executable, `simulate` with a --db that must stay byte for byte untouched and `plan` on a
// campaign file, and must exit 2 with the same named error.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/parameters.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

using schema::Parameter;
using schema::ParameterType;
using test_support::contains;

constexpr std::uint64_t kSeed = 20261216;

// One invalid setting: parameter name -> text as typed on the command line.
struct Case {
  std::vector<std::pair<std::string, std::string>> values;
  std::string what;  // for failure messages
};

// Invalid texts for one parameter: its type's impostors and values beyond its bounds.
std::vector<std::string> invalid_texts(const Parameter& p, std::mt19937_64& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::vector<std::string> texts = {"", " ", "abc", "0x10", "1,5", "--"};
  switch (p.type) {
    case ParameterType::real: {
      texts.insert(texts.end(), {"nan", "inf", "-inf", "1e400", "-1e400", "1.0.0", "5 a"});
      if (p.lower) {
        const double below =
            p.lower->value - (0.5 + unit(random)) * std::pow(10.0, exponent(random) % 20);
        texts.push_back(
            schema::exact(p.lower->open ? p.lower->value : std::nextafter(p.lower->value, -1e300)));
        texts.push_back(schema::exact(below));
        texts.push_back("-1e300");
      }
      if (p.upper) {
        texts.push_back(
            schema::exact(p.upper->open ? p.upper->value : std::nextafter(p.upper->value, 1e300)));
        texts.push_back(schema::exact(p.upper->value + (0.5 + unit(random)) * 10.0));
        texts.push_back("1e300");
      }
      break;
    }
    case ParameterType::count:
      texts.insert(texts.end(), {"-1", "1.5", "1e3", "18446744073709551616", "nan", "- 1"});
      texts.push_back(std::to_string(random() >> 1).insert(0, 1, '-'));
      if (p.lower && p.lower->value >= 1.0) texts.push_back(schema::exact(p.lower->value - 1.0));
      if (p.upper) texts.push_back("9223372036854775808");
      break;
    case ParameterType::choice:
      texts.insert(texts.end(), {"CAPPED", "capped ", "none", "1"});
      break;
    case ParameterType::flag:
      break;                       // written through --record and record = {..}, fuzzed below
    case ParameterType::interval:  // steps (an integer) or a strain (a number with a fraction)
      texts.insert(texts.end(), {"0", "-1", "0.0", "-0.5", "nan", "inf", "-inf", "1e400",
                                 "18446744073709551616", "1e-300", "1e300", "- 1"});
      break;
    case ParameterType::path:  // no such file; and (box is always given) a file that gives box
      texts.insert(texts.end(), {"no/such/file.data", "."});
      break;
    case ParameterType::fractions:  // unknown observables, fractions outside (0, 1)
      texts.insert(texts.end(), {"sigma_plus=0", "sigma_plus=1", "sigma_plus=-0.5", "Phi=1e300",
                                 "sigmaplus=0.02", "sigma_plus=0.02,phi=0.03", "sigma_plus=nan",
                                 "sigma_plus", "sigma_plus=0.02,"});
      break;
    case ParameterType::table:  // unknown kinds and keys, values outside their ranges
      texts.insert(texts.end(),
                   {"trimodal", "bidisperse,ratio=5", "bidisperse,fraction=1",
                    "bidisperse,ratio=nan", "uniform,min=1.2,max=0.8", "lognormal,sigma=0",
                    "bidisperse,sigma=0.2", "bidisperse,ratio", "kind=given"});
      break;
  }
  return texts;
}

std::vector<Case> cases() {
  std::mt19937_64 random(kSeed);
  std::vector<Case> all;
  for (const auto& p : schema::parameters()) {
    if (p.type == ParameterType::flag) continue;
    for (const auto& text : invalid_texts(p, random))
      all.push_back({{{p.name, text}}, p.name + " = '" + text + "'"});
  }
  // Conflicting pairs and cross-checks.
  all.push_back({{{"tau", "1e-6"}, {"tau_scaled", "1"}}, "two torques"});
  all.push_back({{{"warmup_strain", "1"}, {"warmup_time", "1"}}, "two warm-up windows"});
  all.push_back({{{"measure_strain", "1"}, {"measure_time", "1"}}, "two measurement windows"});
  all.push_back({{{"gamma_dot", "0"}, {"tau_scaled", "2"}}, "tau_scaled without shear"});
  all.push_back({{{"gamma_dot", "0"}}, "a strain window without shear"});
  all.push_back({{{"dt", "1e-300"}}, "a window beyond 2^62 steps"});
  all.push_back({{{"measure_strain", "1e300"}}, "a window beyond 2^62 steps"});
  all.push_back({{{"box", "1e300"}}, "a box beyond memory"});
  all.push_back(
      {{{"nu", "0.8954"}, {"box", "10"}}, "N = 29 disks in L = 10 is above close packing"});
  all.push_back({{{"nu", "0.01"}, {"box", "8"}}, "fewer than 2 disks"});
  all.push_back({{{"profile_bin_width", "30"}, {"box", "20"}}, "a profile bin wider than the box"});
  all.push_back({{{"g0_fit_width", "3"}}, "a g0 fit beyond gr_range - 2"});
  all.push_back({{{"gr_range", "2.005"}}, "gr_range below 2 + gr_bin_width"});
  all.push_back(
      {{{"measure_time", "0.1"}, {"sample_interval", "50"}}, "a window without a sample"});
  return all;
}

// The names of the parameters a case's error may name: those it sets, and their group.
bool names_one_of(const std::string& key, const Case& c) {
  for (const auto& [name, text] : c.values) {
    if (key == name) return true;
    const Parameter* p = schema::find_parameter(name);
    for (const auto& q : schema::parameters())
      if (!p->group.empty() && q.group == p->group && key == q.name) return true;
  }
  // Cross-checks may name the quantity that is now wrong (a strain window, N, the box).
  static const std::set<std::string> cross = {"warmup_strain", "measure_strain",   "nu",
                                              "box",           "tau_scaled",       "g0_fit_width",
                                              "gr_bin_width",  "profile_bin_width"};
  return cross.contains(key);
}

// The library's verdict: the error both entry points print (or "" when accepted).
engine::SceneError library_error(const Case& c) {
  schema::GivenValues given;
  try {
    for (const auto& [name, text] : c.values)
      given[name] = schema::parse_value(*schema::find_parameter(name), text);
    if (!given.contains("box")) given["box"] = 20.0;
    schema::resolve(given);
  } catch (const engine::SceneError& e) {
    return e;
  }
  return engine::SceneError("", "");
}

// The value as TOML: a number TOML can read stays a number, anything else becomes a string
// (a wrong type for a number).
std::string as_toml(const Parameter& p, const std::string& text) {
  if (p.type == ParameterType::choice || p.type == ParameterType::path) return "\"" + text + "\"";
  // "a=0.1,b=0.2" as the table { a = 0.1, b = 0.2 }; anything else a string (a wrong type).
  if (p.type == ParameterType::fractions) {
    std::string table;
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t comma = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, comma - start);
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) return "\"" + text + "\"";
      table += (table.empty() ? "" : ", ") + item.substr(0, eq) + " = " + item.substr(eq + 1);
      start = comma + 1;
    }
    if (table.empty() || text.back() == ',') return "\"" + text + "\"";
    return "{ " + table + " }";
  }
  static const std::set<std::string> toml_specials = {"nan", "inf", "-inf"};
  if (toml_specials.contains(text)) return text;
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  const bool plain = !text.empty() && end == text.c_str() + text.size() &&
                     text.find_first_of("xX ,") == std::string::npos && text != "1e400" &&
                     text != "-1e400" && text != "18446744073709551616";
  if (plain && (text.find_first_of(".eE") != std::string::npos || p.type == ParameterType::count ||
                p.type == ParameterType::interval))
    return text;
  if (plain) return text + ".0";
  return "\"" + text + "\"";
}

std::string campaign_of(const Case& c) {
  std::string scene;
  bool box = false, nu = false;
  for (const auto& [name, text] : c.values) {
    scene += name + " = " + as_toml(*schema::find_parameter(name), text) + "\n";
    box = box || name == "box";
    nu = nu || name == "nu";
  }
  if (!box) scene += "box = 20\n";
  return "[campaign]\nseed = 1\n[scene]\n" + scene + "[grid]\n" +
         (nu ? "mu = [0.3]\n" : "nu = [0.5]\n");
}

TEST(Fuzz, EveryInvalidParameterValueIsRefusedByNameBySimulateAndByACampaign) {
  const auto start = std::chrono::steady_clock::now();
  test_support::TempDir dir;
  // A store that holds a complete run: every refused simulate must leave it byte for byte.
  const auto db = dir / "store.sqlite";
  const auto made = test_support::run_spinshear(
      {"simulate", "--quiet", "--box", "10", "--gamma-dot", "0.05", "--warmup-strain", "0.01",
       "--measure-strain", "0.05", "--sample-interval", "5", "--db", db.string()},
      dir.path());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string store_bytes = test_support::read_text(db);

  std::size_t library_cases = 0, campaign_cases = 0, executable_cases = 0, run_cases = 0;
  std::mt19937_64 random(kSeed + 1);
  const std::vector<Case> all = cases();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    // The shared validator: a named error.
    const engine::SceneError e = library_error(c);
    ++library_cases;
    ASSERT_FALSE(e.key().empty()) << c.what << " was accepted";
    EXPECT_TRUE(names_one_of(e.key(), c)) << c.what << ": " << e.key() << ": " << e.what();
    EXPECT_TRUE(contains(e.what(), e.key()))
        << c.what << ": the message must name the parameter: " << e.what();

    // A campaign file with the same value(s): an error located at one of their keys (the seed
    // and the replica are not keys of a file: a campaign derives them).
    const bool in_campaigns = std::all_of(c.values.begin(), c.values.end(), [](const auto& v) {
      return schema::find_parameter(v.first)->scope == schema::ParameterScope::everywhere;
    });
    const std::string text = in_campaigns ? campaign_of(c) : "";
    if (in_campaigns) {
      const auto errors = test_support::errors_of(text);
      ++campaign_cases;
      const bool located = std::any_of(errors.begin(), errors.end(), [&](const Diagnostic& d) {
        const std::string key = d.key.substr(d.key.rfind('.') + 1);
        return d.line > 0 && (names_one_of(key, c) || names_one_of("record." + key, c));
      });
      std::string listed;
      for (const auto& d : errors) listed += d.to_string() + "\n";
      EXPECT_TRUE(located) << c.what << ":\n" << text << listed;
    }

    // A sample through the executable: exit 2, the same message, the store untouched.
    if (random() % 8 != 0) continue;
    ++executable_cases;
    std::vector<std::string> arguments = {"simulate", "--quiet", "--db", db.string()};
    bool box = false;
    for (const auto& [name, value] : c.values) {
      // "--nu=" would take the next argument as its value: an empty one goes on its own.
      if (value.empty()) {
        arguments.insert(arguments.end(), {schema::find_parameter(name)->option, value});
      } else {
        arguments.push_back(schema::find_parameter(name)->option + "=" + value);
      }
      box = box || name == "box";
    }
    if (!box) arguments.push_back("--box=20");
    const auto r = test_support::run_spinshear(arguments, dir.path());
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_TRUE(contains(r.err, e.what())) << c.what << ": " << r.err << "\nexpected " << e.what();
    EXPECT_EQ(test_support::read_text(db), store_bytes) << c.what << " changed the store";
    EXPECT_FALSE(std::filesystem::exists(db.string() + "-wal")) << c.what;

    if (!in_campaigns) continue;
    test_support::write_text(dir / "fuzz.toml", text);
    const auto plan = test_support::run_spinshear(
        {"plan", (dir / "fuzz.toml").string(), "--rate", "1e6"}, dir.path());
    EXPECT_EQ(plan.exit_code, 2) << c.what << ": " << plan.err;
    EXPECT_TRUE(contains(plan.err, "fuzz.toml:")) << plan.err;
    // And `run`, every other time: refused before its folder exists.
    if (executable_cases % 2 != 0) continue;
    const auto folder = dir / "fuzz.runs";
    const auto run = test_support::run_spinshear(
        {"run", (dir / "fuzz.toml").string(), "--dir", folder.string()}, dir.path());
    ++run_cases;
    EXPECT_EQ(run.exit_code, 2) << c.what << ": " << run.err;
    EXPECT_TRUE(contains(run.err, "fuzz.toml:")) << run.err;
    EXPECT_FALSE(std::filesystem::exists(folder)) << c.what;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << library_cases << " cases through the validator, " << campaign_cases
            << " campaign files, " << executable_cases << " through the executable (simulate "
            << "and plan), " << run_cases << " through run, in " << seconds << " s\n";
  EXPECT_GE(library_cases, 200u);  // its time is printed, not asserted: the machine is shared
}

// The keys of a campaign file that are not run parameters: [campaign], grid blocks, ranges,
// overrides and record tables, each with values of the wrong type or out of range.
TEST(Fuzz, EveryOtherCampaignKeyRefusesInvalidValuesByName) {
  struct KeyCase {
    std::string text;  // the file
    std::string key;   // the key the error must name
  };
  const std::string grid = "[grid]\nnu = [0.5]\n";
  std::vector<KeyCase> all;
  for (const std::string& v :
       std::vector<std::string>{"-1", "1.5", "\"1\"", "true", "[1]", "nan", "-9223372036854775808"})
    all.push_back({"[campaign]\nseed = " + v + "\n" + grid, "campaign.seed"});
  for (const std::string& v : std::vector<std::string>{"0", "-1", "2.0", "\"2\"", "false", "inf"})
    all.push_back({"[campaign]\nseed = 1\nreplicas = " + v + "\n" + grid, "campaign.replicas"});
  for (const std::string& v : std::vector<std::string>{"1", "0", "\"false\"", "[true]", "nan"})
    all.push_back({"[campaign]\nseed = 1\nmerge = " + v + "\n" + grid, "campaign.merge"});
  for (const std::string& v : std::vector<std::string>{"1", "true", "[\"a\"]", "1.5"}) {
    all.push_back({"[campaign]\nseed = 1\nname = " + v + "\n" + grid, "campaign.name"});
    all.push_back(
        {"[campaign]\nseed = 1\ndescription = " + v + "\n" + grid, "campaign.description"});
    all.push_back({"[campaign]\nseed = 1\n[grid]\nname = " + v + "\nnu = [0.5]\n", "grid.name"});
  }
  for (const std::string& v : std::vector<std::string>{"\"x\"", "true", "[]", "[\"a\"]", "[true]"})
    all.push_back({"[campaign]\nseed = 1\n[grid]\nnu = " + v + "\n", "grid.nu"});
  for (const std::string& v : std::vector<std::string>{"0", "-1", "1.5", "\"3\""})
    all.push_back(
        {"[campaign]\nseed = 1\n[grid]\nmu = { from = 0.1, to = 0.5, count = " + v + " }\n",
         "grid.mu.count"});
  for (const std::string& v : std::vector<std::string>{"\"a\"", "false", "[1]"}) {
    const std::string log = v == "false" ? "1" : v;
    all.push_back({"[campaign]\nseed = 1\n[grid]\nmu = { from = " + v + ", to = 0.5, count = 3 }\n",
                   "grid.mu.from"});
    all.push_back({"[campaign]\nseed = 1\n[grid]\nmu = { from = 0.1, to = " + v + ", count = 3 }\n",
                   "grid.mu.to"});
    all.push_back({"[campaign]\nseed = 1\n[grid]\nmu = { from = 0.1, to = 0.5, count = 3, log = " +
                       log + " }\n",
                   "grid.mu.log"});
  }
  all.push_back(
      {"[campaign]\nseed = 1\n[grid]\nmu = { from = -0.1, to = 0.5, count = 3, log = "
       "true }\n",
       "grid.mu"});
  for (const std::string& v : std::vector<std::string>{"1", "\"x\"", "[1, 2]", "true"}) {
    const std::string flag = v == "true" ? "nan" : v;
    all.push_back({"[campaign]\nseed = 1\n[scene]\nrecord = { collisions = " + flag + " }\n" + grid,
                   "scene.record.collisions"});
    all.push_back({"[campaign]\nseed = 1\n[scene]\nrecord = " + v + "\n" + grid, "scene.record"});
  }
  for (const std::string& v : std::vector<std::string>{"\"x\"", "true", "1"})
    all.push_back(
        {"[campaign]\nseed = 1\n" + grid + "[[override]]\nwhere = " + v + "\nset = { box = 30 }\n",
         "override[1].where"});
  for (const std::string& v : std::vector<std::string>{"0", "-1", "\"2\""})
    all.push_back({"[campaign]\nseed = 1\n" + grid +
                       "[[override]]\nwhere = { nu = 0.5 }\nset = "
                       "{ replicas = " +
                       v + " }\n",
                   "override[1].set.replicas"});
  for (const auto& p : schema::parameters()) {
    if (p.scope != schema::ParameterScope::everywhere || p.name.starts_with("record.")) continue;
    const bool text = p.type == ParameterType::choice || p.type == ParameterType::path;
    const std::string wrong = text ? "1" : "\"1\"";
    all.push_back({"[campaign]\nseed = 1\n" + grid +
                       "[[override]]\nwhere = { nu = 0.5 }\nset = "
                       "{ " +
                       p.name + " = " + wrong + " }\n",
                   "override[1].set." + p.name});
  }

  for (const auto& c : all) {
    const auto errors = test_support::errors_of(c.text);
    const bool named = std::any_of(errors.begin(), errors.end(), [&](const Diagnostic& d) {
      return d.key == c.key && d.line > 0;
    });
    std::string listed;
    for (const auto& d : errors) listed += d.to_string() + "\n";
    EXPECT_TRUE(named) << c.text << "must name " << c.key << "; gave:\n" << listed;
  }
  EXPECT_GE(all.size(), 70u);
}

// ---------------------------------------------------------------------------------------------
// Every option of every subcommand, from CLI11's own list (`spinshear help --options`): hostile
// values (NaN, infinities, negatives, huge and empty values, folders, devices, missing files,
// line breaks and escapes) on a command that is valid without them. Each must end in exit 0 or
// a usage error (exit 2) that names the option, never a signal, an uncaught exception, exit 1 (a
// failure that is not the user's mistake) or a hang; no store it was not asked to write changes,
// and nothing raw reaches the terminal.

// An argument as a failure message shows it: control characters written out.
std::string shown(const std::string& text) {
  std::string out;
  for (const char c : text)
    out += static_cast<unsigned char>(c) < 0x20 ? fmt::format("\\x{:02x}", c) : std::string(1, c);
  return out;
}

// spinshear ARGUMENTS with `folder` as its working directory, so that a file a case names
// relatively (--write-model abc) is written there, not where the suite runs.
test_support::ProcessResult run_in(const std::vector<std::string>& arguments,
                                   const std::filesystem::path& folder) {
  // Built by appends: GCC 12 misreads a chain of + on strings here (-Wrestrict).
  const auto append_quoted = [](std::string& out, const std::string& text) {
    out.append(" '");
    for (const char c : text) out.append(c == '\'' ? "'\\''" : std::string(1, c));
    out.append("'");
  };
  std::string command = "cd";
  append_quoted(command, folder.string());
  command.append(" && exec");
  append_quoted(command, SPINSHEAR_BINARY);
  for (const auto& a : arguments) append_quoted(command, a);
  return test_support::run_shell(command, folder);
}

struct CliOption {
  std::string command, name, type;
  bool positional = false, takes_value = false;
};

std::vector<CliOption> cli_options(const std::filesystem::path& scratch) {
  const auto r = test_support::run_spinshear({"help", "--options"}, scratch);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<CliOption> all;
  const nlohmann::json list = nlohmann::json::parse(r.out);
  for (const auto& command : list["commands"])
    for (const auto& o : command["options"]) {
      CliOption option;
      option.command = command["command"];
      option.name =
          o["names"].empty() ? o["name"].get<std::string>() : o["names"][0].get<std::string>();
      option.type = o["type"];
      option.positional = o["positional"];
      option.takes_value = o["takes_value"];
      all.push_back(option);
    }
  return all;
}

// The hostile values of an option, by the type CLI11 gives it ("FLOAT:in [0, 1]" -> FLOAT).
std::vector<std::string> hostile_values(const CliOption& o, const std::filesystem::path& dir) {
  const std::string type = o.type.substr(0, o.type.find(':'));
  std::vector<std::string> values = {"", "abc"};
  if (type == "FLOAT" || type == "NUMBER" || type == "FLOAT ...")
    values.insert(values.end(), {"nan", "inf", "-inf", "-1", "1e400", "1e-300", "0"});
  else if (type == "UINT" || type == "INT" || type == "INTEGER" || type == "UINT ...")
    values.insert(values.end(), {"-1", "1.5", "18446744073709551616", "0", "1e3"});
  else
    values.insert(values.end(), {"/dev/null", dir.string(), (dir / "no/such/file").string(), "a\nb",
                                 "\x1b[2J", "-", "x;y"});
  return values;
}

TEST(Fuzz, EveryOptionOfEverySubcommandRefusesHostileValuesByName) {
  const auto start = std::chrono::steady_clock::now();
  test_support::TempDir dir;
  const auto path = [&dir](const std::string& name) { return (dir / name).string(); };
  // The inputs every command reads: a complete store, a campaign of one run with its folder
  // and database, and an accuracy model.
  const auto made = test_support::run_spinshear(
      {"simulate", "--quiet", "--box", "10", "--gamma-dot", "0.05", "--warmup-strain", "0.01",
       "--measure-strain", "0.05", "--sample-interval", "5", "--record", "all", "--snapshot-every",
       "20", "--db", path("s.sqlite")},
      dir.path());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  // Two runs of one state at two time steps: what `report cost` compares.
  test_support::write_text(dir / "c.toml",
                           "[campaign]\nname = \"c\"\nseed = 1\n[scene]\nbox = 10.0\n"
                           "warmup_strain = 0.01\nmeasure_strain = 0.05\nsample_interval = 5\n"
                           "[[grid]]\nname = \"a\"\nnu = [0.5]\nmu = [0.3]\ngamma_dot = [0.05]\n"
                           "[[grid]]\nname = \"b\"\nnu = [0.5]\nmu = [0.3]\ngamma_dot = [0.05]\n"
                           "[[override]]\nwhere = { grid = \"b\" }\nset = { dt = 0.005 }\n");
  const auto ran =
      test_support::run_spinshear({"run", path("c.toml"), "--quiet", "--jobs", "1"}, dir.path());
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  test_support::write_text(dir / "accuracy-model.toml",
                           test_support::read_text(std::filesystem::path(SPINSHEAR_CAMPAIGNS_DIR) /
                                                   "accuracy-model.toml"));
  const std::vector<std::string> protected_files = {path("s.sqlite"), path("c.toml"),
                                                    path("c.runs/campaign.sqlite"),
                                                    path("accuracy-model.toml")};
  std::map<std::string, std::string> bytes;
  for (const auto& f : protected_files) bytes[f] = test_support::read_text(f);

  // A valid, quick invocation of each command; the fuzzed option is added to it.
  const std::map<std::string, std::vector<std::string>> base = {
      {"simulate",
       {"simulate", "--quiet", "--box", "10", "--gamma-dot", "0.05", "--warmup-strain", "0.01",
        "--measure-strain", "0.02", "--sample-interval", "5"}},
      {"plan", {"plan", path("c.toml"), "--rate", "1e6", "--summary"}},
      {"run", {"run", path("c.toml"), "--dry-run"}},
      {"run-one", {"run-one", path("c.toml"), "--index", "0", "--quiet"}},
      {"status", {"status", path("c.runs")}},
      {"merge", {"merge", path("c.runs"), "--out", path("m.sqlite")}},
      {"tables", {"tables", path("s.sqlite"), "--out", path("t")}},
      {"fit", {"fit", path("s.sqlite")}},
      {"export", {"export", path("s.sqlite"), "--list"}},
      {"report cost", {"report", "cost", path("c.runs/campaign.sqlite"), "--out", path("r")}},
      {"help", {"help"}},
  };
  // Options that only make sense beside another (a value of --tolerance, of --backend slurm).
  const std::map<std::string, std::vector<std::string>> companions = {
      {"plan --confidence", {"--tolerance", "5%"}},
      {"plan --model", {"--tolerance", "5%"}},
      {"plan --write", {"--tolerance", "5%"}},
      {"run --max-parallel", {"--backend", "slurm"}},
      {"run --sbatch-arg", {"--backend", "slurm"}},
      {"export --out", {"--format", "extxyz"}},
      {"export --format", {"--out", path("frames.out")}},
  };

  std::size_t cases = 0;
  std::set<std::string> commands;
  std::mt19937_64 random(kSeed + 2);
  for (const CliOption& o : cli_options(dir.path())) {
    if (o.name == "--version" || o.command == "help") continue;
    ASSERT_TRUE(base.contains(o.command)) << "no base invocation for `" << o.command << "`";
    commands.insert(o.command);
    std::vector<std::string> values =
        o.takes_value ? hostile_values(o, dir.path()) : std::vector<std::string>{""};
    // The engine's options (the registry's, fuzzed in full above) and the commands that run a
    // simulation get a sample of three values; the others every value.
    const bool slow = o.command == "simulate" || o.command == "run-one";
    if (slow && values.size() > 3) {
      std::shuffle(values.begin(), values.end(), random);
      values.resize(3);
    }
    for (const std::string& value : values) {
      std::vector<std::string> arguments = base.at(o.command);
      if (o.positional) {
        // The command's first positional (a file or a folder) replaced by the value.
        const std::size_t at = o.command == "report cost" ? 2 : 1;
        if (arguments.size() <= at) continue;
        arguments[at] = value;
      } else {
        if (auto it = companions.find(o.command + " " + o.name); it != companions.end())
          arguments.insert(arguments.end(), it->second.begin(), it->second.end());
        arguments.push_back(o.name);
        if (o.takes_value) arguments.push_back(value);
      }
      std::string typed;
      for (const auto& a : arguments) typed.append("'").append(shown(a)).append("' ");
      // Each case in a folder of its own: a file one writes (plan --write x) is not the next
      // one's input.
      const std::filesystem::path scratch = dir / ("case-" + std::to_string(cases));
      std::filesystem::create_directory(scratch);
      const auto r = run_in(arguments, scratch);
      ++cases;
      // A valid value that makes the work fail as work exits 1: a run that reaches an overlap
      // limit, or a model written (or a cost reported) from the base campaign, which has no
      // accuracy series to fit.
      const bool run_failed =
          r.exit_code == 1 &&
          (contains(r.err, "the run became unstable") ||
           contains(r.err, "no sheared state has a dt, a box and a window") ||
           contains(r.err, "no state has two settings that differ in one knob"));
      EXPECT_EQ(r.signal, 0) << typed << ": killed by signal " << r.signal << "\n" << r.err;
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2 || run_failed)
          << typed << ": exit " << r.exit_code << "\n"
          << r.err;
      if (r.exit_code == 2 && !o.positional) {
        EXPECT_TRUE(contains(r.err, o.name) || contains(r.err, o.name.substr(2)))
            << typed << ": the error does not name " << o.name << "\n"
            << r.err;
      }
      EXPECT_FALSE(contains(r.err, "terminate called")) << typed << "\n" << r.err;
      EXPECT_EQ((r.out + r.err).find('\x1b'), std::string::npos)
          << typed << ": an escape reached the terminal";
      for (const auto& f : protected_files)
        EXPECT_EQ(test_support::read_text(f), bytes[f]) << typed << " changed " << f;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << cases << " hostile values on the options of " << commands.size() << " commands, in "
            << seconds << " s\n";
  EXPECT_EQ(commands.size(), base.size() - 1);  // every command but help has options to fuzz
  EXPECT_GE(cases, 300u);
}

}  // namespace
}  // namespace spinshear::runner

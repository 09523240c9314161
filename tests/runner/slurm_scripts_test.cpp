// Names never become code (issue 24, item 2): the job scripts of the Slurm backend quote every
// name and path they hold, for bash and for sbatch's #SBATCH lines, and refuse one with a control
// character. The scripts are checked with `bash -n` and run with a stub in place of spinshear,
// which records the arguments it was given; the real Slurm submits hostile names in
// slurm_backend_test.sh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "spinshear/runner/campaign.hpp"
#include "spinshear/runner/campaign_dir.hpp"
#include "spinshear/runner/slurm_backend.hpp"
#include "spinshear/runner/subprocess.hpp"
#include "spinshear/schema/run_memory.hpp"
#include "support/campaigns.hpp"
#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace spinshear::runner {
namespace {

namespace fs = std::filesystem;
using namespace test_support;

const std::string kGrid = "[[grid]]\nnu = [0.5, 0.7]\nmu = 0.3\ngamma_dot = 1e-2\n";

// Every file or folder under `root` whose name holds `marker`: what an injected `touch` made.
std::vector<std::string> made_by_injection(const fs::path& root, const std::string& marker) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.path().filename().string().find(marker) != std::string::npos &&
        entry.path().filename().string().find("$(") == std::string::npos)
      found.push_back(entry.path());
  return found;
}

int bash(const std::string& command) {
  const int status = std::system(("bash -c " + shell_quote(command)).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(SlurmScripts, HostileNamesAndPathsAreQuotedAndTheScriptsRunAsWritten) {
  TempDir tmp;
  // Everything a shell or sbatch could take for syntax, in the folder, the file, the name, the
  // executable's path and an sbatch option.
  const std::string hostile = "a b 'q' \"d\" $(touch INJECTED) `touch INJECTED` #c ;x &y %j";
  fs::create_directories(tmp / hostile);
  const fs::path file = tmp / hostile / "camp $(touch INJECTED).toml";
  std::string text = campaign_text("name 'x' $(touch INJECTED) # y", 1.0, kGrid);
  write_text(file, text);
  const Campaign campaign = load_campaign(file);
  const CampaignDir dir(tmp / hostile / "runs folder $(touch INJECTED)");
  // A stub spinshear that writes each argument it gets on a line of its own.
  const fs::path stub = tmp / hostile / "spin shear $(touch INJECTED)";
  write_text(stub,
             "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > \"$STUB_OUT\"\n");
  fs::permissions(stub, fs::perms::owner_all);
  SlurmOptions options;
  options.executable = stub;
  options.sbatch_args = {"--comment=a b # c \"q\"", "--partition=short"};
  std::vector<std::string> ids;
  for (const auto& run : campaign.runs) ids.push_back(run.id());
  const fs::path folder = dir.slurm() / "1";
  const SlurmSubmission s = slurm_scripts(campaign, dir, ids, options, folder);

  fs::create_directories(folder);
  write_text(folder / "array.sh", s.array_script);
  write_text(folder / "merge.sh", s.merge_script);
  EXPECT_EQ(bash("bash -n " + shell_quote((folder / "array.sh").string())), 0) << s.array_script;
  EXPECT_EQ(bash("bash -n " + shell_quote((folder / "merge.sh").string())), 0) << s.merge_script;
  // The #SBATCH lines hold their values whole: the quoted output path and sbatch option.
  const fs::path root = fs::absolute(dir.root());
  std::string pattern;
  for (const char c : (fs::absolute(folder)).string())
    pattern += c == '%' ? std::string("%%") : std::string(1, c);
  std::string quoted_output = "\"";
  for (const char c : pattern + "/task-%a.out") {
    if (c == '"' || c == '\\') quoted_output += '\\';
    quoted_output += c;
  }
  quoted_output += "\"";
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --output=" + quoted_output + "\n"))
      << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "#SBATCH \"--comment=a b # c \\\"q\\\"\"\n"))
      << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --partition=short\n")) << s.array_script;

  // Run as Slurm runs them: the stub gets exactly the arguments, and nothing else ran.
  for (std::size_t task = 0; task < ids.size(); ++task) {
    const fs::path out = tmp / ("array-" + std::to_string(task) + ".args");
    ASSERT_EQ(bash("cd " + shell_quote(tmp.path().string()) + " && SLURM_ARRAY_TASK_ID=" +
                   std::to_string(task) + " STUB_OUT=" + shell_quote(out.string()) + " bash " +
                   shell_quote((folder / "array.sh").string())),
              0);
    EXPECT_EQ(
        lines_of(read_text(out)),
        (std::vector<std::string>{"run-one", (fs::absolute(folder) / "campaign.toml").string(),
                                  "--dir", root.string(), "--run", ids[task]}));
  }
  const fs::path merge_out = tmp / "merge.args";
  ASSERT_EQ(bash("cd " + shell_quote(tmp.path().string()) +
                 " && STUB_OUT=" + shell_quote(merge_out.string()) + " bash " +
                 shell_quote((folder / "merge.sh").string())),
            0);
  EXPECT_EQ(lines_of(read_text(merge_out)), (std::vector<std::string>{"merge", root.string()}));
  EXPECT_TRUE(made_by_injection(tmp.path(), "INJECTED").empty());
}

// The scripts ask for the time and memory the plan estimates, with the margins of
// slurm_backend.hpp, and say so; an --sbatch-arg with --time or --mem replaces the script's.
TEST(SlurmScripts, TheScriptsAskForThePlansTimeAndMemoryWithAMarginUnlessGiven) {
  TempDir tmp;
  const fs::path file = tmp / "camp.toml";
  write_text(file, campaign_text("limits", 1.0, kGrid));
  const Campaign campaign = load_campaign(file);
  const CampaignDir dir(tmp / "runs");
  std::vector<std::string> ids;
  double bytes = 0;
  for (const auto& run : campaign.runs) {
    ids.push_back(run.id());
    bytes = std::max(bytes, schema::estimate_memory(run.spec).bytes);
  }
  SlurmOptions options;
  options.executable = "/bin/true";
  options.task_seconds = 1000;  // 3 x 1000 s = 50 min
  options.merge_seconds = 30;   // 90 s: the minimum of 10 min
  const SlurmSubmission s = slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1");
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --time=00:50:00\n")) << s.array_script;
  const auto mebibytes = static_cast<long long>(std::ceil(2.0 * bytes / (1024.0 * 1024.0)));
  EXPECT_GT(mebibytes, 64);  // at least twice the engine's 32 MiB base
  EXPECT_TRUE(contains(s.array_script, "#SBATCH --mem=" + std::to_string(mebibytes) + "M\n"))
      << s.array_script;
  EXPECT_TRUE(contains(s.array_script, "# --time: 3 x the plan's estimate of the slowest run"))
      << s.array_script;
  EXPECT_TRUE(contains(s.merge_script, "#SBATCH --time=00:10:00\n")) << s.merge_script;
  EXPECT_FALSE(contains(s.merge_script, "--mem")) << s.merge_script;
  // A day and more in Slurm's D-HH:MM:SS.
  options.task_seconds = 40000;  // 3 x = 33 h 20 min
  EXPECT_TRUE(contains(slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1").array_script,
                       "#SBATCH --time=1-09:20:00\n"));

  // The user's limits replace the script's own (and --mem-per-cpu, which sbatch refuses beside
  // --mem, too).
  options.sbatch_args = {"--time=02:00:00", "--mem-per-cpu=500M"};
  const SlurmSubmission given = slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1");
  EXPECT_FALSE(contains(given.array_script, "#SBATCH --time=1-")) << given.array_script;
  EXPECT_FALSE(contains(given.array_script, "#SBATCH --mem=")) << given.array_script;
  EXPECT_TRUE(contains(given.array_script, "#SBATCH --time=02:00:00\n")) << given.array_script;
  EXPECT_TRUE(contains(given.array_script, "#SBATCH --mem-per-cpu=500M\n")) << given.array_script;
  options.sbatch_args = {"-t5"};
  EXPECT_FALSE(contains(slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1").array_script,
                        "#SBATCH --time="));
  // Without an estimate, no --time.
  options.sbatch_args.clear();
  options.task_seconds = 0;
  EXPECT_FALSE(contains(slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1").array_script,
                        "--time"));
}

TEST(SlurmScripts, AControlCharacterInANameOrAPathIsRefusedAndNothingIsWritten) {
  TempDir tmp;
  const fs::path file = tmp / "camp.toml";
  write_text(file, campaign_text("camp", 1.0, kGrid));
  const Campaign campaign = load_campaign(file);
  std::vector<std::string> ids;
  for (const auto& run : campaign.runs) ids.push_back(run.id());
  auto refused = [&](const CampaignDir& dir, const SlurmOptions& options, const std::string& what) {
    try {
      slurm_scripts(campaign, dir, ids, options, dir.slurm() / "1");
      ADD_FAILURE() << what << " was written into a script";
    } catch (const ScriptTextError& e) {
      EXPECT_TRUE(contains(e.what(), what)) << e.what();
      EXPECT_TRUE(contains(e.what(), "control character")) << e.what();
      EXPECT_FALSE(contains(e.what(), "\n")) << "the message prints the name raw: " << e.what();
    }
  };
  // The reproducers: a --dir with a newline (through #SBATCH --output=) and an --sbatch-arg.
  refused(CampaignDir(tmp / "runs\ntouch INJECTED"), {}, "--dir");
  SlurmOptions newline_arg;
  newline_arg.sbatch_args = {"--partition=short\ntouch INJECTED"};
  refused(CampaignDir(tmp / "runs"), newline_arg, "--sbatch-arg");
  SlurmOptions executable;
  executable.executable = tmp / "spin\rshear";
  refused(CampaignDir(tmp / "runs"), executable, "--spinshear");
  // A campaign file whose path has a newline.
  fs::create_directories(tmp / "sub\ndir");
  const fs::path odd = tmp / "sub\ndir" / "camp.toml";
  write_text(odd, campaign_text("camp", 1.0, kGrid));
  const Campaign odd_campaign = load_campaign(odd);
  try {
    slurm_scripts(odd_campaign, CampaignDir(tmp / "runs"), ids, {}, tmp / "runs/slurm/1");
    ADD_FAILURE() << "a campaign path with a newline was written into a script";
  } catch (const ScriptTextError& e) {
    EXPECT_TRUE(contains(e.what(), "the campaign file's path")) << e.what();
  }

  // Through the command line: exit 2, the option named, no folder made.
  const ProcessResult cli = spinshear("run " + file.string() + " --backend slurm --dry-run --dir " +
                                          shell_quote((tmp / "runs\ntouch INJECTED").string()),
                                      tmp.path());
  EXPECT_EQ(cli.exit_code, 2) << cli.all();
  EXPECT_TRUE(contains(cli.err, "--dir")) << cli.err;
  EXPECT_FALSE(fs::exists(tmp / "runs\ntouch INJECTED"));
  const ProcessResult arg = spinshear(
      "run " + file.string() +
          " --backend slurm --dry-run --sbatch-arg=" + shell_quote("--time=1\ntouch INJECTED"),
      tmp.path());
  EXPECT_EQ(arg.exit_code, 2) << arg.all();
  EXPECT_TRUE(contains(arg.err, "--sbatch-arg")) << arg.err;
  EXPECT_FALSE(fs::exists(tmp / "camp.runs"));
  EXPECT_TRUE(made_by_injection(tmp.path(), "INJECTED").empty());
}

// A campaign's name and its grid names go into job scripts and onto terminals: a line break or
// an escape sequence (which recolours or clears a terminal) is refused where the file gives it,
// and the error shows it written out, never raw.
TEST(SlurmScripts, ANameWithALineBreakOrAnEscapeIsRefusedByTheCampaignReader) {
  TempDir tmp;
  // U+009B is CSI, the C1 form of ESC [, which some terminals obey as well.
  for (const std::string& name :
       {std::string("a\\ntouch INJECTED"), std::string("\\u001b[2J"), std::string("\\u009b2J")}) {
    const fs::path file = tmp / "named.toml";
    write_text(file, "[campaign]\nname = \"" + name + "\"\nseed = 1\n" + kGrid);
    const ProcessResult r = spinshear("plan " + file.string() + " --rate 1e6", tmp.path());
    EXPECT_EQ(r.exit_code, 2) << r.all();
    EXPECT_TRUE(contains(r.err, "named.toml:2: campaign.name: holds a control character")) << r.err;
    EXPECT_EQ(r.all().find('\x1b'), std::string::npos) << "an escape reached the terminal";
    write_text(file, "[campaign]\nseed = 1\n[[grid]]\nname = \"" + name +
                         "\"\nnu = 0.5\nmu = 0.3\ngamma_dot = 1e-2\n");
    const ProcessResult grid = spinshear("plan " + file.string() + " --rate 1e6", tmp.path());
    EXPECT_EQ(grid.exit_code, 2) << grid.all();
    EXPECT_TRUE(contains(grid.err, "grid[1].name: holds a control character")) << grid.err;
    EXPECT_EQ(grid.all().find('\x1b'), std::string::npos);
  }
  // A file name with a line break gives a name that is one line (the name defaults to the
  // file's stem); one with an escape is refused on the command line, as every value with one.
  const fs::path broken = tmp / "odd\nname.toml";
  write_text(broken, "[campaign]\nseed = 1\n" + kGrid);
  const ProcessResult r =
      spinshear("plan " + shell_quote(broken.string()) + " --rate 1e6", tmp.path());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_TRUE(contains(r.out, "campaign odd\\nname (")) << r.out;
  const fs::path escaped = tmp / "odd\x1b[2Jname.toml";
  write_text(escaped, "[campaign]\nseed = 1\n" + kGrid);
  const ProcessResult e =
      spinshear("plan " + shell_quote(escaped.string()) + " --rate 1e6", tmp.path());
  EXPECT_EQ(e.exit_code, 2) << e.all();
  EXPECT_TRUE(contains(e.err, "holds a control character")) << e.err;
  EXPECT_EQ(e.all().find('\x1b'), std::string::npos);
}

}  // namespace
}  // namespace spinshear::runner

// `spinshear tables` and `spinshear fit` on small real stores: tiny runs executed into run stores
// and merged into a campaign database that feeds all nine figures, and a one-run store that
// feeds only some, so that the others are skipped with their messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/plots.hpp"
#include "spinshear/analysis/tables_output.hpp"
#include "spinshear/version.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"
#include "support/stores.hpp"
#include "support/temp_dir.hpp"

namespace sa = spinshear::analysis;
namespace sc = spinshear::schema;
namespace test_support = spinshear::test_support;
namespace fs = std::filesystem;
using test_support::Csv;
using test_support::ProcessOptions;
using test_support::read_csv;
using test_support::run_spinshear;
using test_support::TempDir;

namespace {

class TablesCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    std::vector<spinshear::schema::RunSpec> specs;
    // ν = 0.7, μ = 0.3: a torque sweep at two shear rates (figures 1–6).
    for (double tau_scaled : {0.0, 6.0, 12.0})
      specs.push_back(test_support::tiny_spec(0.7, 0.3, 1e-2, tau_scaled));
    for (double tau_scaled : {0.0, 6.0})
      specs.push_back(test_support::tiny_spec(0.7, 0.3, 5e-3, tau_scaled));
    // ν = 0.8, μ = 0.3: a torque sweep (figures 3, 7, 8).
    for (double tau_scaled : {0.0, 20.0, 40.0})
      specs.push_back(test_support::tiny_spec(0.8, 0.3, 5e-3, tau_scaled, 1.0));
    campaign_ = new fs::path(dir_->path() / "campaign.sqlite");
    run_files_ =
        new std::vector<fs::path>(test_support::build_campaign(specs, dir_->path(), *campaign_));
    // One untorqued run at ν = 0.5: feeds figures 2, 4 and 5 only.
    sparse_ = new fs::path(dir_->path() / "sparse.sqlite");
    fs::create_directories(dir_->path() / "sparse-runs");
    test_support::build_campaign({test_support::tiny_spec(0.5, 0.3, 1e-2, 0.0)},
                                 dir_->path() / "sparse-runs", *sparse_);
  }
  static void TearDownTestSuite() {
    delete run_files_;
    delete campaign_;
    delete sparse_;
    delete dir_;
  }
  static TempDir* dir_;
  static fs::path* campaign_;
  static fs::path* sparse_;
  static std::vector<fs::path>* run_files_;
};
TempDir* TablesCommand::dir_ = nullptr;
fs::path* TablesCommand::campaign_ = nullptr;
fs::path* TablesCommand::sparse_ = nullptr;
std::vector<fs::path>* TablesCommand::run_files_ = nullptr;

const std::vector<std::string> kAllTables = {
    "runs",    "figure1", "figure2_g0",        "figure2_jamming",
    "figure3", "figure4", "figure4_reference", "figure5",
    "figure6", "figure7", "figure8",           "figure8_coefficients",
    "figure9"};

// Every column of every table is documented in docs/analysis.md as `name`.
void expect_documented(const Csv& csv, const std::string& table) {
  static const std::string doc = test_support::read_text(SPINSHEAR_ANALYSIS_DOC);
  ASSERT_FALSE(doc.empty()) << "docs/analysis.md is missing";
  EXPECT_NE(doc.find("`" + table + ".csv`"), std::string::npos) << table << " is not documented";
  ASSERT_EQ(csv.units.size(), csv.header.size())
      << table << ": the # units: line has " << csv.units.size() << " units";
  for (std::size_t i = 0; i < csv.header.size(); ++i) {
    const std::string& name = csv.header[i];
    EXPECT_EQ(name.find_first_of(" []"), std::string::npos) << table << ": header " << name;
    EXPECT_FALSE(csv.units[i].empty()) << table << ": column " << name << " has no unit";
    EXPECT_NE(doc.find("`" + name + "`"), std::string::npos)
        << table << ": column " << name << " undocumented";
  }
}

// No cell is NaN or infinite text; these columns are filled in every row.
void expect_filled(const Csv& csv, const std::string& table,
                   const std::vector<std::string>& columns) {
  ASSERT_FALSE(csv.rows.empty()) << table << " has no rows";
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    ASSERT_EQ(csv.rows[r].size(), csv.header.size()) << table << " row " << r;
    for (const auto& cell : csv.rows[r]) {
      EXPECT_EQ(cell.find("nan"), std::string::npos) << table << " row " << r;
      EXPECT_EQ(cell.find("inf"), std::string::npos) << table << " row " << r;
    }
    for (const auto& c : columns) {
      const double x = csv.number(r, c);
      EXPECT_TRUE(std::isfinite(x)) << table << " row " << r << " column " << c << " is empty";
    }
  }
}

}  // namespace

TEST_F(TablesCommand, WritesEveryFigureOfARichCampaignWithDocumentedColumns) {
  const fs::path out = dir_->path() / "tables";
  const auto result = run_spinshear(
      {"tables", campaign_->string(), "--out", out.string(), "--theta-bins", "9"}, dir_->path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err.find("skipped"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("9 of 9 figures written"), std::string::npos) << result.err;
  // What a figure leaves out is named with the reason: ν = 0.8 was sheared at one rate only.
  EXPECT_NE(result.err.find("figure 1: nu = 0.8, mu = 0.3 left out: sheared at one rate only"),
            std::string::npos)
      << result.err;

  std::map<std::string, Csv> tables;
  for (const auto& name : kAllTables) {
    const fs::path file = out / (name + ".csv");
    ASSERT_TRUE(fs::exists(file)) << name << " missing; stderr:\n" << result.err;
    EXPECT_NE(result.out.find(file.string()), std::string::npos);
    tables[name] = read_csv(file);
    expect_documented(tables[name], name);
    // The comment lines name the code version, the source and the runs that fed the table.
    const auto& comments = tables[name].comments;
    ASSERT_GE(comments.size(), 4u);
    EXPECT_EQ(comments[1], std::string("code_version: ") + spinshear::code_version());
    EXPECT_EQ(comments[2], "source: " + campaign_->string());
    EXPECT_EQ(comments[3].rfind("runs (", 0), 0u) << comments[3];
  }
  // Which runs fed each figure.
  EXPECT_NE(tables["runs"].comments[3].find("runs (8)"), std::string::npos);
  EXPECT_NE(tables["figure1"].comments[3].find("runs (5)"), std::string::npos);
  // Both series are torque sweeps: figures 7 and 8 are drawn for both.
  EXPECT_NE(tables["figure7"].comments[3].find("runs (8)"), std::string::npos);

  expect_filled(tables["runs"], "runs",
                {"nu", "mu", "gamma_dot", "r", "r_err", "sigma_plus_tilde", "sigma_plus_tilde_err",
                 "sigma_minus_tilde", "p_tilde", "Phi_tilde", "T_t", "T_t_err", "T_r", "g0",
                 "g0_err", "g0_gr", "beta_bar", "beta_bar_err", "collisions"});
  expect_filled(tables["figure1"], "figure1",
                {"gamma_dot", "r", "r_err", "sigma_plus_tilde", "sigma_plus_tilde_err",
                 "sigma_minus_tilde", "sigma_minus_tilde_err"});
  EXPECT_EQ(tables["figure1"].rows.size(), 5u);
  expect_filled(tables["figure2_g0"], "figure2_g0",
                {"nu", "g0", "g0_err", "g0_gr", "g0_low_density"});
  EXPECT_EQ(tables["figure2_g0"].rows.size(), 3u);  // the three untorqued points
  expect_filled(tables["figure2_jamming"], "figure2_jamming",
                {"delta_nu", "side", "p_tilde", "p_tilde_err", "g0"});
  expect_filled(tables["figure3"], "figure3", {"n_int", "collisions", "P", "P_err"});
  expect_filled(tables["figure4"], "figure4",
                {"theta", "collisions", "P_theta", "P_theta_err", "beta_walton_braun", "P_no_spin",
                 "P_spin_model"});
  EXPECT_EQ(tables["figure4"].rows.size(), 2u * 9u);  // two (ν, μ) series, nine bins
  expect_filled(tables["figure4_reference"], "figure4_reference",
                {"theta", "beta_walton_braun", "P_spin_model"});
  expect_filled(tables["figure5"], "figure5",
                {"beta_bar", "beta_bar_err", "beta_eff", "delta_beta", "C_min"});
  expect_filled(tables["figure6"], "figure6",
                {"minus_r", "sigma_plus_contact_tilde", "sigma_plus_kinetic_tilde",
                 "minus_sigma_minus_tilde", "beta_eff", "lun_sigma_plus_contact_beta_eff",
                 "lun_sigma_plus_kinetic_beta_eff", "lun_minus_sigma_minus_beta_eff"});
  expect_filled(tables["figure7"], "figure7",
                {"minus_r", "Phi_tilde", "Phi_tilde_err", "Phi_fit", "Phi_fit_err", "Phi_K_tilde",
                 "Phi_K_tilde_err"});
  expect_filled(tables["figure8"], "figure8",
                {"sigma_plus_tilde", "minus_sigma_minus_tilde", "fit_sigma_plus",
                 "fit_minus_sigma_minus", "kanatani_sigma_plus", "kanatani_minus_sigma_minus"});
  // The structure of every point: Z and the hexatic order of the samples.
  expect_filled(
      tables["figure9"], "figure9",
      {"nu", "Z", "Z_err", "psi6_local", "psi6_local_err", "psi6_global", "crystalline_fraction"});
  EXPECT_EQ(tables["figure9"].rows.size(), 8u);
  for (std::size_t r = 0; r < tables["figure9"].rows.size(); ++r) {
    EXPECT_GT(tables["figure9"].number(r, "psi6_local"), 0.0);
    EXPECT_LE(tables["figure9"].number(r, "psi6_local"), 1.0);
  }
  expect_filled(tables["figure8_coefficients"], "figure8_coefficients",
                {"A", "A_err", "B", "B_err", "A_plus", "A_plus_err", "B_plus", "A_minus",
                 "A_minus_err", "kanatani_A_plus", "kanatani_B_plus", "kanatani_A_minus"});

  // P(n_int) sums to 1 per (ν, μ); P(ϑ) integrates to 1 per (ν, μ).
  std::map<std::pair<double, double>, double> p_sum, theta_integral;
  const Csv& three = tables["figure3"];
  for (std::size_t r = 0; r < three.rows.size(); ++r)
    p_sum[{three.number(r, "nu_requested"), three.number(r, "mu")}] += three.number(r, "P");
  EXPECT_EQ(p_sum.size(), 2u);
  for (const auto& [key, sum] : p_sum) EXPECT_NEAR(sum, 1.0, 1e-8);
  const Csv& four = tables["figure4"];
  for (std::size_t r = 0; r < four.rows.size(); ++r)
    theta_integral[{four.number(r, "nu_requested"), four.number(r, "mu")}] +=
        four.number(r, "P_theta") * (four.number(r, "theta_upper") - four.number(r, "theta_lower"));
  for (const auto& [key, integral] : theta_integral) EXPECT_NEAR(integral, 1.0, 1e-8);

  // Kanatani's coefficients are those of the Φ̃ fit: A_+ = A, B_+ = A_− = B/3.
  const Csv& c = tables["figure8_coefficients"];
  ASSERT_EQ(c.rows.size(), 2u);
  for (std::size_t row = 0; row < 2; ++row) {
    EXPECT_NEAR(c.number(row, "kanatani_A_plus"), c.number(row, "A"),
                1e-8 * std::abs(c.number(row, "A")));
    EXPECT_NEAR(c.number(row, "kanatani_B_plus"), c.number(row, "B") / 3.0,
                1e-8 * std::abs(c.number(row, "B")));
    EXPECT_NEAR(c.number(row, "kanatani_A_minus"), c.number(row, "B") / 3.0,
                1e-8 * std::abs(c.number(row, "B")));
  }

  // The same tables from the run files given one by one (no merged database).
  std::vector<std::string> arguments{"tables"};
  for (const auto& f : *run_files_) arguments.push_back(f.string());
  const fs::path separate = dir_->path() / "tables-separate";
  arguments.insert(arguments.end(), {"--out", separate.string(), "--theta-bins", "9"});
  const auto from_files = run_spinshear(arguments, dir_->path());
  ASSERT_EQ(from_files.exit_code, 0) << from_files.err;
  const Csv five_merged = tables["figure5"], five_files = read_csv(separate / "figure5.csv");
  EXPECT_EQ(five_files.rows, five_merged.rows);
}

// A campaign folder is read from its run stores as they are (no merge), and gives the tables of
// its merged database: every line but the one naming the source, and runs.csv's column `file`
// (the file each run was read from). A pruned run is read from the database pruned.txt names.
TEST_F(TablesCommand, ACampaignFolderGivesTheTablesOfItsMergedDatabase) {
  const fs::path folder = dir_->path() / "folder";
  std::vector<std::string> ids;
  for (const fs::path& file : *run_files_) {
    const std::string id = test_support::scalar(file, "SELECT run_id FROM runs");
    fs::create_directories(folder / "runs" / id);
    fs::copy_file(file, folder / "runs" / id / "run.sqlite");
    ids.push_back(id);
  }
  const auto merge = run_spinshear({"merge", folder.string()}, dir_->path());
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  const fs::path database = folder / "campaign.sqlite";
  const auto tables_of = [&](const fs::path& source, const std::string& out) {
    const auto result = run_spinshear(
        {"tables", source.string(), "--out", (dir_->path() / out).string(), "--theta-bins", "9"},
        dir_->path());
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return result;
  };
  const auto merged = tables_of(database, "tables-merged");
  const auto from_folder = tables_of(folder, "tables-folder");
  EXPECT_NE(from_folder.err.find("8 complete run(s) in 8 file(s)"), std::string::npos)
      << from_folder.err;
  for (const auto& name : kAllTables) {
    Csv from_database = read_csv(dir_->path() / "tables-merged" / (name + ".csv"));
    Csv from_stores = read_csv(dir_->path() / "tables-folder" / (name + ".csv"));
    EXPECT_EQ(from_database.comments.at(2), "source: " + database.string()) << name;
    EXPECT_EQ(from_stores.comments.at(2), "source: " + folder.string()) << name;
    from_stores.comments.at(2) = from_database.comments.at(2);
    if (name == "runs") {
      const std::size_t file = from_stores.column("file");
      for (std::size_t r = 0; r < from_stores.rows.size(); ++r) {
        EXPECT_EQ(from_stores.rows[r][file],
                  (folder / "runs" / from_stores.cell(r, "run_id") / "run.sqlite").string());
        from_stores.rows[r][file] = from_database.rows.at(r).at(file);
      }
    }
    EXPECT_EQ(from_stores.comments, from_database.comments) << name;
    EXPECT_EQ(from_stores.header, from_database.header) << name;
    EXPECT_EQ(from_stores.rows, from_database.rows) << name;
  }
  // A pruned run is read from the database its pruned.txt names, in its place in the grid.
  fs::remove(folder / "runs" / ids[3] / "run.sqlite");
  test_support::write_text(folder / "runs" / ids[3] / "pruned.txt",
                           "database " + fs::absolute(database).string() + "\nmerged\n");
  const auto pruned = tables_of(folder, "tables-pruned");
  EXPECT_NE(pruned.err.find("8 complete run(s) in 8 file(s)"), std::string::npos) << pruned.err;
  const Csv runs = read_csv(dir_->path() / "tables-pruned" / "runs.csv");
  ASSERT_EQ(runs.rows.size(), 8u);
  const Csv merged_runs = read_csv(dir_->path() / "tables-merged" / "runs.csv");
  std::size_t pruned_rows = 0;
  for (std::size_t r = 0; r < runs.rows.size(); ++r) {
    EXPECT_EQ(runs.cell(r, "run_id"), merged_runs.cell(r, "run_id")) << "row " << r;
    if (runs.cell(r, "run_id") != ids[3]) continue;
    ++pruned_rows;
    EXPECT_EQ(runs.cell(r, "file"), fs::absolute(database).string());
  }
  EXPECT_EQ(pruned_rows, 1u);
  // fit reads a folder too; a folder that is no campaign's is named.
  EXPECT_EQ(run_spinshear({"fit", folder.string(), "--json"}, dir_->path()).exit_code, 0);
  const auto wrong = run_spinshear({"tables", dir_->path().string()}, dir_->path());
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.err.find("is not a campaign folder"), std::string::npos) << wrong.err;
}

TEST_F(TablesCommand, SkipsTheFiguresAStoreCannotFeedAndSaysWhatTheyNeed) {
  const fs::path out = dir_->path() / "tables-sparse";
  const auto result =
      run_spinshear({"tables", sparse_->string(), "--out", out.string()}, dir_->path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string found = "found nu = 0.5, mu = 0.3 (1 sheared of 1 points)";
  EXPECT_NE(result.err.find("skipped figure 1: figure 1 needs sheared runs of one (nu, mu) at two "
                            "or more shear rates gamma_dot; " +
                            found),
            std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("skipped figure 7: figure 7 needs a torque sweep: sheared runs of one "
                            "(nu, mu) at two or more torques tau_scaled; " +
                            found),
            std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("skipped figure 8: figure 8 needs a torque sweep"), std::string::npos);
  EXPECT_NE(result.err.find("6 of 9 figures written"), std::string::npos) << result.err;
  for (const char* written : {"runs", "figure2_g0", "figure2_jamming", "figure3", "figure4",
                              "figure4_reference", "figure5", "figure6", "figure9"})
    EXPECT_TRUE(fs::exists(out / (std::string(written) + ".csv"))) << written;
  for (const char* skipped : {"figure1", "figure7", "figure8", "figure8_coefficients"})
    EXPECT_FALSE(fs::exists(out / (std::string(skipped) + ".csv"))) << skipped;
  expect_filled(read_csv(out / "figure5.csv"), "figure5", {"beta_bar", "beta_eff"});

  // The command's routine as the Python module calls it: the same files, the same bytes, the
  // command's lines as its messages.
  sa::TablesRequest request;
  request.files = request.sources = {*sparse_};
  request.out = dir_->path() / "tables-sparse-library";
  std::vector<std::string> told;
  std::vector<fs::path> tables;
  sa::TablesEvents events;
  events.message = [&](const std::string& line) { told.push_back(line); };
  events.table_written = [&](const fs::path& path, const sa::Table&) { tables.push_back(path); };
  const sa::TablesReport report = sa::write_tables(request, events);
  EXPECT_EQ(report.figures, 9u);
  EXPECT_EQ(report.figures_written, 6u);
  EXPECT_EQ(report.written, tables);
  EXPECT_EQ(report.written.size(), 9u);
  for (const fs::path& written : report.written)
    EXPECT_EQ(test_support::read_text(written), test_support::read_text(out / written.filename()))
        << written;
  EXPECT_NE(
      std::find(told.begin(), told.end(), "6 of 9 figures written to " + request.out.string()),
      told.end());
  EXPECT_TRUE(std::any_of(told.begin(), told.end(), [](const std::string& line) {
    return line.starts_with("skipped figure 7: figure 7 needs a torque sweep");
  }));
  request.load.runs_where = "run < 0";
  try {
    sa::write_tables(request);
    ADD_FAILURE() << "no run satisfies run < 0";
  } catch (const sa::NothingToTabulate& e) {
    EXPECT_EQ(e.cause(), sa::NothingToTabulate::Cause::no_run_satisfies_where);
    EXPECT_NE(std::string(e.what()).find("run < 0"), std::string::npos) << e.what();
  }
}

TEST_F(TablesCommand, PlotsWithGnuplotAndSaysHowToGetItWithout) {
  ASSERT_TRUE(sa::detect_gnuplot().has_value())
      << "gnuplot is a dependency of the project (scripts/setup.sh installs gnuplot-nox)";
  const fs::path out = dir_->path() / "tables-plot";
  const auto result =
      run_spinshear({"tables", campaign_->string(), "--out", out.string(), "--plot"}, dir_->path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (int k = 1; k <= 9; ++k) {
    const fs::path png = out / ("figure" + std::to_string(k) + ".png");
    ASSERT_TRUE(fs::exists(png)) << png << "\n" << result.err;
    const std::string bytes = test_support::read_text(png);
    ASSERT_GT(bytes.size(), 1000u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    EXPECT_TRUE(fs::exists(out / ("figure" + std::to_string(k) + ".gp")));
  }

  // The scripts name their picture relative to their own folder: rerun from there, they redraw.
  fs::remove(out / "figure4.png");
  const auto redraw = test_support::run_shell("cd '" + out.string() + "' && gnuplot figure4.gp");
  ASSERT_EQ(redraw.exit_code, 0) << redraw.all();
  EXPECT_TRUE(fs::exists(out / "figure4.png"));
  EXPECT_EQ(test_support::read_text(out / "figure4.gp").find(out.string()), std::string::npos)
      << "the script holds an absolute path";

  // --format pdf: vector pictures (pdfcairo), each a valid PDF of one page.
  const fs::path pdf_out = dir_->path() / "tables-pdf";
  const auto pdf = run_spinshear(
      {"tables", campaign_->string(), "--out", pdf_out.string(), "--plot", "--format", "pdf"},
      dir_->path());
  ASSERT_EQ(pdf.exit_code, 0) << pdf.err;
  for (int k = 1; k <= 9; ++k) {
    const fs::path file = pdf_out / ("figure" + std::to_string(k) + ".pdf");
    ASSERT_TRUE(fs::exists(file)) << file << "\n" << pdf.err;
    EXPECT_EQ(test_support::read_text(file).substr(0, 5), "%PDF-");
    const auto info = test_support::run_shell("pdfinfo '" + file.string() + "'");
    ASSERT_EQ(info.exit_code, 0) << info.all();
    EXPECT_NE(info.out.find("Pages:           1"), std::string::npos) << info.all();
  }
  // --format svg, and a format gnuplot has no terminal for is refused by name.
  const auto svg =
      run_spinshear({"tables", campaign_->string(), "--out", (dir_->path() / "tables-svg").string(),
                     "--plot", "--format", "svg"},
                    dir_->path());
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_NE(test_support::read_text(dir_->path() / "tables-svg" / "figure8.svg").find("<svg"),
            std::string::npos);
  const auto bad =
      run_spinshear({"tables", campaign_->string(), "--plot", "--format", "jpeg"}, dir_->path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--format"), std::string::npos) << bad.err;

  // Without gnuplot on PATH the tables are still written and the message says what to install.
  const fs::path bare = dir_->path() / "tables-no-gnuplot";
  ProcessOptions no_gnuplot;
  no_gnuplot.path_variable = "/nonexistent";
  const auto without = run_spinshear(
      {"tables", campaign_->string(), "--out", bare.string(), "--plot"}, dir_->path(), no_gnuplot);
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_NE(without.err.find("apt-get install gnuplot-nox"), std::string::npos) << without.err;
  EXPECT_TRUE(fs::exists(bare / "figure8.csv"));
  EXPECT_FALSE(fs::exists(bare / "figure1.png"));
}

// --runs is one SQL condition (issue 24, item 8): "nu < 0.4); SELECT 1" exited 0 and silently
// ignored its tail, and a recursive query hung tables for minutes. Both are usage errors now,
// the second stopped by a time limit that the error names.
TEST_F(TablesCommand, ARunsConditionIsOneExpressionAndCannotHang) {
  for (const std::string where : {"nu < 0.4); SELECT 1", "nu < 0.9; SELECT 1", "nu < (0.4"}) {
    const auto r = run_spinshear({"tables", campaign_->string(), "--out",
                                  (dir_->path() / "tables-where").string(), "--runs", where},
                                 dir_->path());
    EXPECT_EQ(r.exit_code, 2) << where << ": " << r.all();
    EXPECT_NE(r.err.find("--runs \"" + where + "\""), std::string::npos) << r.err;
  }
  // A condition that never ends is stopped after runs_seconds (10 s for the commands).
  sa::LoadOptions options;
  options.runs_where =
      "run IN (WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT x FROM c)";
  options.runs_seconds = 0.5;
  const auto start = std::chrono::steady_clock::now();
  try {
    sa::load_campaign({*campaign_}, options);
    ADD_FAILURE() << "the recursive condition ended";
  } catch (const sa::RunsConditionError& e) {
    EXPECT_NE(std::string(e.what()).find("ran longer than 0.5 s"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
  // A plain condition still selects.
  options.runs_where = "nu_requested = 0.8";
  EXPECT_EQ(sa::load_campaign({*campaign_}, options).runs.size(), 3u);
}

// matching_runs (the Python module's `where`) takes the condition of --runs with its guards: one
// expression, a time limit; it selects runs of any status, in key order.
TEST_F(TablesCommand, MatchingRunsTakesTheRunsConditionWithItsGuards) {
  sc::StoreOptions read_only;
  read_only.read_only = true;
  read_only.create = false;
  sc::Store store(*campaign_, read_only);
  const std::vector<std::int64_t> all = sa::matching_runs(store, *campaign_, "");
  EXPECT_EQ(all.size(), static_cast<std::size_t>(store.count("SELECT run FROM runs")));
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end()));
  EXPECT_EQ(sa::matching_runs(store, *campaign_, "nu_requested = 0.8").size(),
            static_cast<std::size_t>(store.count("SELECT run FROM runs WHERE nu_requested = 0.8")));
  for (const std::string where : {"nu < 0.4); SELECT 1", "nu < 0.9; SELECT 1", "nu < (0.4"})
    EXPECT_THROW(sa::matching_runs(store, *campaign_, where), sa::RunsConditionError) << where;
  EXPECT_THROW(sa::matching_runs(store, *campaign_, "no_such_column > 1"), sa::RunsConditionError);
  try {
    sa::matching_runs(store, *campaign_,
                      "run IN (WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) "
                      "SELECT x FROM c)",
                      0.5);
    ADD_FAILURE() << "the recursive condition ended";
  } catch (const sa::RunsConditionError& e) {
    EXPECT_NE(std::string(e.what()).find("ran longer than 0.5 s"), std::string::npos) << e.what();
  }
}

// A figure with nothing to draw stopped --plot with exit 1 and no later picture (issue 24, item
// 9): a one-run store feeds figures whose panels are empty; each is skipped with its message and
// the other pictures are drawn.
TEST_F(TablesCommand, PlotSkipsAFigureWithNothingToDrawAndDrawsTheRest) {
  const fs::path out = dir_->path() / "tables-sparse-plot";
  const auto r =
      run_spinshear({"tables", sparse_->string(), "--out", out.string(), "--plot"}, dir_->path());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.err.find("--plot: no picture of figure"), std::string::npos) << r.err;
  std::size_t pictures = 0, tables = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    pictures += entry.path().extension() == ".png";
    tables += entry.path().extension() == ".csv";
  }
  EXPECT_GE(pictures, 2u) << r.all();
  EXPECT_GT(tables, pictures) << r.all();  // the skipped figures' tables are written
  EXPECT_TRUE(fs::exists(out / "figure5.png")) << r.all();  // drawn after a skipped one
}

// The SQL recipe of docs/python.md (its second way), taken from the doc itself, reads the store's
// views and every table of the folder with pandas.
TEST_F(TablesCommand, PandasRecipeOfDocsPythonReadsTheStoreAndTheTables) {
  const fs::path out = dir_->path() / "tables-pandas";
  const auto tables =
      run_spinshear({"tables", campaign_->string(), "--out", out.string()}, dir_->path());
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  const std::string doc = test_support::read_text(SPINSHEAR_PYTHON_DOC);
  const auto section = doc.find("## The second way: SQL and CSV");
  ASSERT_NE(section, std::string::npos) << "docs/python.md has no section on SQL and CSV";
  const auto begin = doc.find("```python\n", section);
  ASSERT_NE(begin, std::string::npos) << "docs/python.md has no python block";
  const auto end = doc.find("```", begin + 10);
  const fs::path recipe = dir_->path() / "recipe.py";
  { std::ofstream(recipe) << doc.substr(begin + 10, end - begin - 10); }
  // Debian's python3-pandas belongs to the system interpreter (a pyenv python3 on PATH lacks it).
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const auto run = test_support::run_shell(
      python + " '" + recipe.string() + "' '" + campaign_->string() + "' '" + out.string() + "'",
      dir_->path());
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("8 runs"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("unit of beta_bar: 1"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("figure9.csv: 8 rows"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("figure4.csv: 60 rows"), std::string::npos) << run.out;
}

TEST_F(TablesCommand, FitReportsEverySeriesAsJsonAndAsATable) {
  const auto json_run = run_spinshear({"fit", campaign_->string(), "--json"}, dir_->path());
  ASSERT_EQ(json_run.exit_code, 0) << json_run.err;
  const auto j = nlohmann::json::parse(json_run.out);
  EXPECT_EQ(j["runs"], 8);
  ASSERT_EQ(j["series"].size(), 2u);
  for (const auto& s : j["series"]) {
    SCOPED_TRACE(s.dump());
    EXPECT_TRUE(s["beta_bar"]["value"].is_number());
    EXPECT_TRUE(s["beta_bar"]["error"].is_number());
    EXPECT_TRUE(s["beta_eff"]["value"].is_number());
    EXPECT_GE(s["beta_eff"]["value"].get<double>(), -1.0);
    EXPECT_LE(s["beta_eff"]["value"].get<double>(), 1.0);
    EXPECT_TRUE(s["dissipation"]["A"].is_number());
    EXPECT_TRUE(s["dissipation"]["B_error"].is_number());
    EXPECT_TRUE(s["sigma_plus"]["A_plus"].is_number());
    EXPECT_TRUE(s["sigma_minus"]["A_minus"].is_number());
    EXPECT_NEAR(s["kanatani"]["A_minus"].get<double>(), s["dissipation"]["B"].get<double>() / 3.0,
                1e-9);
    // Φ̃ = σ̃_+ + 2 σ̃_− r exactly per run, so the fits are consistent: B ≈ B_+ + 2 A_−.
    const double B = s["dissipation"]["B"], B_plus = s["sigma_plus"]["B_plus"],
                 A_minus = s["sigma_minus"]["A_minus"];
    EXPECT_NEAR(B, B_plus + 2.0 * A_minus,
                0.25 * std::abs(B) + 5.0 * s["dissipation"]["B_error"].get<double>());
  }
  EXPECT_NEAR(j["series"][0]["nu_requested"].get<double>(), 0.7, 1e-12);
  EXPECT_EQ(j["series"][0]["points"], 5);
  EXPECT_EQ(j["series"][1]["points"], 3);

  const auto table = run_spinshear({"fit", campaign_->string()}, dir_->path());
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* text : {"nu = 0.7, mu = 0.3", "nu = 0.8, mu = 0.3", "beta_bar", "beta_eff",
                           "Phi~ = A + B r^2", "A_+", "B_+", "A_-", "Kanatani", "(B/3)"})
    EXPECT_NE(table.out.find(text), std::string::npos) << text << " missing from\n" << table.out;

  // --nu chooses a series, --runs a condition on the runs table; a bad condition is named.
  const auto chosen =
      run_spinshear({"fit", campaign_->string(), "--json", "--nu", "0.8"}, dir_->path());
  ASSERT_EQ(chosen.exit_code, 0) << chosen.err;
  const auto only = nlohmann::json::parse(chosen.out);
  ASSERT_EQ(only["series"].size(), 1u);
  EXPECT_NEAR(only["series"][0]["nu_requested"].get<double>(), 0.8, 1e-12);
  EXPECT_NE(chosen.err.find("5 run(s) outside the chosen nu {0.8} left out"), std::string::npos)
      << chosen.err;
  const auto where = run_spinshear(
      {"fit", campaign_->string(), "--json", "--runs", "gamma_dot > 0.006"}, dir_->path());
  ASSERT_EQ(where.exit_code, 0) << where.err;
  EXPECT_EQ(nlohmann::json::parse(where.out)["runs"], 3);
  const auto broken =
      run_spinshear({"fit", campaign_->string(), "--runs", "no_such_column = 1"}, dir_->path());
  EXPECT_NE(broken.exit_code, 0);
  EXPECT_NE(broken.err.find("--runs"), std::string::npos) << broken.err;

  // A file that is not a store is an error naming the file.
  const fs::path junk = dir_->path() / "junk.sqlite";
  { std::ofstream(junk) << "not a database"; }
  const auto bad = run_spinshear({"fit", junk.string()}, dir_->path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find(junk.string()), std::string::npos) << bad.err;
}

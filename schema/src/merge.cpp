#include "spinshear/schema/merge.hpp"

#include <unistd.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "spinshear/schema/collision_rows.hpp"
#include "spinshear/schema/collision_sums.hpp"
#include "spinshear/schema/run_store.hpp"

namespace spinshear::schema {

namespace {

// The columns of `table` in the campaign except the keys that merging renumbers.
std::string copied_columns(Store& store, const std::string& table) {
  Statement s = store.prepare("SELECT name FROM main.pragma_table_info(?) ORDER BY cid");
  s.bind(1, std::string_view(table));
  std::string columns;
  while (s.step()) {
    const std::string name = s.column_text(0);
    if (name == "run" || name == "collision_id" || name == "row_key") continue;
    columns += (columns.empty() ? "" : ", ") + ("\"" + name + "\"");
  }
  return columns;
}

// Tables of run data copied as they are, the run renumbered. Checkpoints are never merged: a
// complete run's final state (what it grows from) stays in its own store.
constexpr const char* kRunTables[] = {"summaries",
                                      "run_results",
                                      "sample_rows",
                                      "pair_distribution",
                                      "profiles",
                                      "snapshots",
                                      "run_segments",
                                      "contact_distribution",
                                      "roughness_by_angle",
                                      "roughness_by_run",
                                      "particles",
                                      "collision_sums",
                                      "collision_angle_sums",
                                      "collision_block_sums",
                                      "collision_block_interference",
                                      "collision_roughness_cells"};
// The collisions keep their engine order, numbered on from the campaign's last collision_id
// (over both tables, so that the view collisions has one key). collision_rows is keyed by
// (run - 1) << 32 | collision_id (collision_rows.hpp), collision_rows_double by collision_id.
constexpr const char* kCollisionTables[] = {"collision_rows", "collision_rows_double"};

// SQL of the keys of run ?N's rows in collision_rows, as in collision_keys().
std::string run_keys(const std::string& run) {
  return "row_key BETWEEN (" + run + " - 1) << 32 AND ((" + run + " - 1) << 32) + 4294967295";
}

}  // namespace

namespace {

// The tables of a campaign database whose rows belong to a run (a column `run`), besides runs.
std::vector<std::string> tables_with_runs(Store& campaign) {
  Statement tables = campaign.prepare(
      "SELECT m.name FROM main.sqlite_schema AS m, pragma_table_info(m.name) AS c WHERE "
      "m.type = 'table' AND m.name <> 'runs' AND c.name = 'run' ORDER BY m.name");
  std::vector<std::string> names;
  while (tables.step()) names.push_back(tables.column_text(0));
  return names;
}

// Whether the keys are 1..n in run_id order and the collision ids 1..M in (run, id) order.
bool keys_in_order(Store& campaign) {
  if (campaign.count("SELECT 1 FROM (SELECT run, row_number() OVER (ORDER BY run_id) AS k FROM "
                     "main.runs) WHERE run <> k LIMIT 1") > 0)
    return false;
  // Each run's ids a block of consecutive numbers, the blocks one after the other in run order:
  // from collision_ranges (one row per run, kept with the rows by the writer, the merge and the
  // renumbering), not from the view collisions, which decodes every row (minutes for 1e8).
  Statement blocks = campaign.prepare(
      "SELECT first_collision_id, last_collision_id, collisions FROM main.collision_ranges "
      "ORDER BY run");
  std::int64_t next = 1;
  while (blocks.step()) {
    if (blocks.column_int(0) != next || blocks.column_int(1) - next + 1 != blocks.column_int(2))
      return false;
    next += blocks.column_int(2);
  }
  return true;
}

}  // namespace

bool renumber_runs(Store& campaign) {
  if (keys_in_order(campaign)) return false;
  Transaction transaction(campaign);
  // Through negative keys, so that no row ever takes a key another row still has.
  campaign.execute(
      "CREATE TEMP TABLE run_keys AS SELECT run AS old, row_number() OVER (ORDER BY run_id) AS "
      "new FROM main.runs");
  campaign.execute("CREATE UNIQUE INDEX temp.run_keys_old ON run_keys (old)");
  std::vector<std::string> tables = tables_with_runs(campaign);
  tables.emplace_back("runs");
  for (const std::string& table : tables) {
    campaign.execute("UPDATE main." + table +
                     " SET run = -(SELECT new FROM temp.run_keys WHERE old = run)");
    campaign.execute("UPDATE main." + table + " SET run = -run");
  }
  // collision_rows has no run column: its rows move with their key, from the old run's range.
  std::vector<std::pair<std::int64_t, std::int64_t>> runs;  // (new, old), in the new order
  {
    Statement keys = campaign.prepare("SELECT new, old FROM temp.run_keys ORDER BY new");
    while (keys.step()) runs.emplace_back(keys.column_int(0), keys.column_int(1));
  }
  campaign.execute("DROP TABLE temp.run_keys");
  // The collisions of each run keep their order (the engine's) and follow the runs' order. A
  // run's rows are in one of the two tables (its collision precision); collision_ranges moves
  // with them. The new keys are negative until every run has moved.
  std::int64_t base = 1;
  for (const auto& [run, old] : runs) {
    const std::string key = std::to_string(run);
    for (const char* table : kCollisionTables) {
      const bool keyed = std::string_view(table) == "collision_rows";
      campaign.execute(
          keyed ? "CREATE TEMP TABLE collision_ids AS SELECT row_key AS old, row_key & 4294967295 "
                  "AS old_id, " +
                      std::to_string(base) +
                      " - 1 + row_number() OVER (ORDER BY row_key) AS new FROM main.collision_rows "
                      "WHERE " +
                      run_keys(std::to_string(old))
                : "CREATE TEMP TABLE collision_ids AS SELECT collision_id AS old, collision_id AS "
                  "old_id, " +
                      std::to_string(base) +
                      " - 1 + row_number() OVER (ORDER BY collision_id) AS new FROM "
                      "main.collision_rows_double WHERE run = " +
                      key);
      const std::int64_t count = campaign.count("SELECT 1 FROM temp.collision_ids");
      if (count > 0) {
        if (base - 1 + count >= kCollisionIdLimit)
          throw StoreError(campaign.path(),
                           "numbers more than 2^32 collisions: it cannot be renumbered");
        campaign.execute("CREATE UNIQUE INDEX temp.collision_ids_old ON collision_ids (old)");
        if (keyed)
          campaign.execute("UPDATE main.collision_rows SET row_key = -(((" + key +
                           " - 1) << 32) + (SELECT new FROM temp.collision_ids WHERE old = "
                           "row_key)) WHERE " +
                           run_keys(std::to_string(old)));
        else
          campaign.execute(
              "UPDATE main.collision_rows_double SET collision_id = -(SELECT new FROM "
              "temp.collision_ids WHERE old = collision_id) WHERE run = " +
              key);
        campaign.execute(
            "UPDATE main.collision_ranges SET first_collision_id = first_collision_id + "
            "(SELECT min(new) - min(old_id) FROM temp.collision_ids), last_collision_id = "
            "last_collision_id + (SELECT min(new) - min(old_id) FROM temp.collision_ids) WHERE "
            "run = " +
            key);
      }
      base += count;
      campaign.execute("DROP TABLE temp.collision_ids");
    }
  }
  campaign.execute("UPDATE main.collision_rows SET row_key = -row_key WHERE row_key < 0");
  campaign.execute(
      "UPDATE main.collision_rows_double SET collision_id = -collision_id WHERE collision_id < 0");
  transaction.commit();
  return true;
}

void remove_run(Store& campaign, const std::string& run_id) {
  Statement key = campaign.prepare("SELECT run FROM main.runs WHERE run_id = ?");
  key.bind(1, std::string_view(run_id));
  if (!key.step()) return;
  const std::string run = std::to_string(key.column_int(0));
  key = Statement();
  for (const char* table : kRunTables)
    campaign.execute(std::string("DELETE FROM main.") + table + " WHERE run = " + run);
  campaign.execute("DELETE FROM main.collision_rows WHERE " + run_keys(run));
  campaign.execute("DELETE FROM main.collision_rows_double WHERE run = " + run);
  campaign.execute("DELETE FROM main.collision_ranges WHERE run = " + run);
  campaign.execute("DELETE FROM main.runs WHERE run = " + run);
}

void check_merge_target(Store& campaign) {
  const std::int64_t unfinished = campaign.count("SELECT 1 FROM runs") -
                                  count_runs(campaign, RunStatus::complete) +
                                  campaign.count("SELECT 1 FROM checkpoints WHERE final = 0");
  if (unfinished > 0)
    throw StoreError(campaign.path(),
                     "holds a run that is not complete: it is a run's own store, not a campaign "
                     "database; merge into a file of its own (by default DIR/campaign.sqlite), "
                     "nothing was written");
  const bool runs = campaign.count("SELECT 1 FROM runs LIMIT 1") > 0;
  const bool indexed = campaign.count(
                           "SELECT 1 FROM sqlite_schema WHERE type = 'index' AND "
                           "name = 'collisions_by_run'") > 0;
  if (runs && !indexed)
    throw StoreError(campaign.path(),
                     "is a run's own store (it holds a run but not the indexes merge builds), not "
                     "a campaign database; merge into a file of its own (by default "
                     "DIR/campaign.sqlite), nothing was written");
}

MergeReport merge_store(Store& campaign, const std::filesystem::path& run_file) {
  check_merge_target(campaign);
  std::error_code error;
  if (std::filesystem::equivalent(campaign.path(), run_file, error))
    throw StoreError(run_file, "cannot merge a store into itself");
  // A store in a folder this user may write is opened like any store first (it is identified,
  // and an older one migrated); one in an archive (a read-only folder or file) is only read.
  const std::filesystem::path folder =
      run_file.has_parent_path() ? run_file.parent_path() : std::filesystem::path(".");
  const bool writable =
      ::access(run_file.c_str(), W_OK) == 0 && ::access(folder.c_str(), W_OK) == 0;
  if (writable) Store source(run_file);
  if (Store check(run_file, {.read_only = true, .create = false});
      check.schema_version() != campaign.schema_version())
    throw StoreError(run_file, "has schema version " + std::to_string(check.schema_version()) +
                                   ", the campaign " + std::to_string(campaign.schema_version()) +
                                   (writable ? ""
                                             : " (it is read-only here, so it cannot be migrated: "
                                               "copy it to a folder you may write and merge "
                                               "the copy)"));

  Statement attach = campaign.prepare("ATTACH DATABASE ? AS source");
  attach.bind(1, std::string_view(run_file.string()));
  attach.run();
  MergeReport report;
  try {
    Transaction transaction(campaign);
    Statement runs =
        campaign.prepare("SELECT run, run_id, status, steps FROM source.runs ORDER BY run");
    Statement present = campaign.prepare("SELECT 1, steps FROM main.runs WHERE run_id = ?");
    const std::string run_columns = copied_columns(campaign, "runs");
    Statement copy_run = campaign.prepare("INSERT INTO main.runs (" + run_columns + ") SELECT " +
                                          run_columns + " FROM source.runs WHERE run = ?");
    std::vector<Statement> copy_rows;
    for (const char* table : kRunTables) {
      const std::string columns = copied_columns(campaign, table);
      copy_rows.push_back(campaign.prepare(std::string("INSERT INTO main.") + table + " (run, " +
                                           columns + ") SELECT ?1, " + columns + " FROM source." +
                                           table + " WHERE run = ?2"));
    }
    // ?3: what turns the source's collision_id into the campaign's.
    std::vector<Statement> copy_collisions;
    {
      const std::string columns = copied_columns(campaign, "collision_rows");
      copy_collisions.push_back(campaign.prepare(
          "INSERT INTO main.collision_rows (row_key, " + columns +
          ") SELECT ((?1 - 1) << 32) + ?3 + (row_key & 4294967295), " + columns +
          " FROM source.collision_rows WHERE " + run_keys("?2") + " ORDER BY row_key"));
      const std::string double_columns = copied_columns(campaign, "collision_rows_double");
      copy_collisions.push_back(campaign.prepare(
          "INSERT INTO main.collision_rows_double (collision_id, run, " + double_columns +
          ") SELECT ?3 + collision_id, ?1, " + double_columns +
          " FROM source.collision_rows_double WHERE run = ?2 ORDER BY collision_id"));
    }
    copy_collisions.push_back(campaign.prepare(
        "INSERT INTO main.collision_ranges SELECT ?1, collisions, ?3 + first_collision_id, "
        "?3 + last_collision_id, first_step_min, first_step_max FROM source.collision_ranges "
        "WHERE run = ?2"));
    // The single rows' largest id is sought run by run, each a seek at the end of its key range
    // (a scan of the whole table for every run merged was quadratic: the fifth fast study's
    // merge fell from 56 to 13 MB/s). The double rows' id is their rowid.
    Statement last_id = campaign.prepare(
        "SELECT max(coalesce((SELECT max((SELECT max(row_key) FROM main.collision_rows c WHERE "
        "c." +
        run_keys("r.run") +
        ") & 4294967295) FROM main.runs r), 0), coalesce((SELECT max(collision_id) FROM "
        "main.collision_rows_double), 0))");
    Statement source_last_id = campaign.prepare(
        "SELECT coalesce((SELECT last_collision_id FROM source.collision_ranges WHERE run = ?1), "
        "0)");
    Statement first_id = campaign.prepare(
        "SELECT coalesce((SELECT first_collision_id FROM source.collision_ranges WHERE run = ?1), "
        "1)");
    while (runs.step()) {
      const std::int64_t source_run = runs.column_int(0);
      const std::string run_id = runs.column_text(1);
      const bool complete = parse_run_status(runs.column_text(2), run_file, runs.column_text(1)) ==
                            RunStatus::complete;
      present.bind(1, std::string_view(run_id));
      const bool known = present.step();
      // A run that grew since it was merged (more steps) replaces its earlier copy.
      const bool grown = known && complete && present.column_int(1) != runs.column_int(3);
      present.reset();
      if (known && !grown) {
        ++report.already_present;
        continue;
      }
      if (!complete) {
        ++report.not_complete;
        continue;
      }
      if (grown) {
        remove_run(campaign, run_id);
        ++report.replaced;
      }
      // The same run stored by an older spinshear over another window (identity version 1),
      // redone because it could not grow: this copy supersedes it.
      Statement canonical = campaign.prepare("SELECT canonical FROM source.runs WHERE run = ?");
      canonical.bind(1, source_run);
      canonical.step();
      const std::string physics = canonical.column_text(0);
      canonical = Statement();
      Statement older = campaign.prepare(
          "SELECT run_id, canonical FROM main.runs WHERE canonical LIKE '%measure_steps=%'");
      std::vector<std::string> superseded;
      while (older.step())
        if (older.column_text(1) != physics &&
            without_window(older.column_text(1)) == with_books(physics))
          superseded.push_back(older.column_text(0));
      older = Statement();
      for (const std::string& id : superseded) {
        remove_run(campaign, id);
        ++report.superseded;
      }
      copy_run.bind(1, source_run);
      copy_run.run();
      Statement key = campaign.prepare("SELECT last_insert_rowid()");
      key.step();
      const std::int64_t campaign_run = key.column_int(0);
      for (Statement& copy : copy_rows) {
        copy.bind(1, campaign_run).bind(2, source_run);
        copy.run();
      }
      last_id.step();
      const std::int64_t last = last_id.column_int(0);
      last_id.reset();
      first_id.bind(1, source_run);
      first_id.step();
      const std::int64_t offset = last - first_id.column_int(0) + 1;
      first_id.reset();
      source_last_id.bind(1, source_run);
      source_last_id.step();
      const std::int64_t numbered = offset + source_last_id.column_int(0);
      source_last_id.reset();
      if (numbered >= kCollisionIdLimit)
        throw StoreError(campaign.path(),
                         "run " + run_id + " would number collision " + std::to_string(numbered) +
                             ": a campaign database numbers fewer than 2^32 collisions; merge "
                             "the rest into another file");
      for (Statement& copy : copy_collisions) {
        copy.bind(1, campaign_run).bind(2, source_run).bind(3, offset);
        copy.run();
      }
      // A run stored before schema version 11 has no collision sums: they are summed here, once.
      if (campaign.count("SELECT 1 FROM main.collision_sums WHERE run = " +
                         std::to_string(campaign_run)) == 0)
        write_collision_sums(
            campaign, campaign_run,
            sum_collision_rows(campaign, campaign_run, kStoredThetaBins, kStoredTimeBlocks));
      ++report.merged;
    }
    runs = Statement();
    campaign.execute(campaign_indexes_sql());
    transaction.commit();
  } catch (const StoreError& e) {
    campaign.execute("DETACH DATABASE source");
    throw StoreError(campaign.path(), "cannot merge " + run_file.string() + ": " + e.reason());
  }
  campaign.execute("DETACH DATABASE source");
  return report;
}

}  // namespace spinshear::schema

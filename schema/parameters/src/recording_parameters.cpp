// The registry's entries of what is recorded, the measurement and the execution (the scene's and
// the protocol's are in parameters.cpp).
#include <algorithm>
#include <string>
#include <vector>

#include "parameter_entries.hpp"

namespace spinshear::schema::entries {

void add_recording_parameters(std::vector<Parameter>& r) {
  const Bound zero_open{0.0, true}, zero_closed{0.0, false};

  // --- what is recorded (Recording) ---
  {
    Parameter p =
        flag_parameter("record.collisions", false,
                       "store every collision of the window (physics.md §7; needs a store)");
    p.identity_key = p.column = "record_collisions";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(s.record.collisions ? "1" : "0");
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.record.collisions); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.collisions = flag(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        flag_parameter("record.samples", false, "store the samples' time series (needs a store)");
    p.identity_key = p.column = "record_samples";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(s.record.samples ? "1" : "0");
    };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.record.samples); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.spec.record.samples = flag(v); };
    r.push_back(std::move(p));
  }
  {  // added after runs were stored: in the identity only when double precision is asked for
    Parameter p;
    p.name = "record.collision_precision";
    p.option = "--collision-precision";
    p.type = ParameterType::choice;
    p.default_value = std::string("single");
    p.choices = {"single", "double"};
    p.help =
        "precision of the stored collision rows: float32's (about 55 B a row in a run's store, "
        "58 B merged) or double "
        "(about 117 B a row; docs/schema.md, collisions)";
    p.needs_store = true;
    p.identity_key = "collision_precision";
    p.omit_at_default = true;
    p.state_neutral = true;  // how the collisions are stored, not the state they come from
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (!s.record.collisions_in_double) return std::nullopt;
      return std::string("double");
    };
    p.column = "collision_precision";
    p.column_type = ColumnType::text;
    p.stored = [](const RunSpec& s) {
      return ParameterValue(std::string(s.record.collisions_in_double ? "double" : "single"));
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.collisions_in_double = std::get<std::string>(v) == "double";
    };
    r.push_back(std::move(p));
  }
  {  // Added after runs were stored, on by default then: in the identity only when left out
     // (those runs keep their ids, and serve the runs without the books, RunSpec::booked).
    Parameter p = flag_parameter(
        "record.collision_books", false,
        "book each collision's friction and dashpot work (friction_work, normal_work; physics.md "
        "§12), at about twice the engine's cost of recording every collision (docs/schema.md, "
        "collisions); false: those columns are NULL");
    p.option = "--collision-books";
    p.needs_store = true;
    p.identity_key = "collision_books";
    p.omit_at_default = true;
    p.state_neutral = true;  // what is recorded: the dynamics are the same to the bit
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (s.record.collision_books || !s.record.collisions) return std::nullopt;
      return std::string("0");
    };
    p.column = "collision_books";
    p.stored = [](const RunSpec& s) { return ParameterValue(s.record.collision_books); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.collision_books = flag(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = flag_parameter("record.gr", true, "compute and store g(r) (needed for g0)");
    // Recorded or not shows in gr_interval (0: no g(r)).
    p.identity_key = "gr_interval";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) {
      return std::optional<std::string>(std::to_string(stored_gr_interval(s)));
    };
    p.column = "record_gr";
    p.stored = [](const RunSpec& s) {
      return ParameterValue(s.record.pair_distribution && s.protocol.gr_interval > 0);
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.record.pair_distribution = flag(v);
    };
    r.push_back(std::move(p));
  }

  {  // added after runs were stored: in the identity only when frames are asked for
    Parameter p;
    p.name = "record.snapshots";
    p.option = "--snapshot-every";
    p.type = ParameterType::interval;
    p.default_value = std::monostate{};
    p.default_text = "— (the final state only)";
    p.lower = Bound{1.0, false};
    p.unit = "steps";
    p.help =
        "a frame of the state every this many steps, or this strain (a float; the final state "
        "is always kept; spinshear export writes them; simulate: with --record snapshots)";
    p.needs_store = true;
    p.apply_last = true;  // a strain needs γ̇ and Δt
    p.identity_key = "record_snapshots";
    p.state_neutral = true;
    p.omit_at_default = true;
    p.identity_text = [](const RunSpec& s) -> std::optional<std::string> {
      if (s.snapshot_every == 0) return std::nullopt;
      return std::to_string(s.snapshot_every);
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.snapshot_every =
          interval_steps(*find_parameter("record.snapshots"), v, run.spec.scene);
    };
    r.push_back(std::move(p));
  }

  // --- the measurement (engine::MeasurementOptions, physics.md §6) ---
  {
    Parameter p =
        real_parameter("gr_range", "--gr-range", 4.0, Bound{2.0, true}, std::nullopt, "a",
                       "g(r) up to this distance (> 2 + gr_bin_width; at most L/3 is used)");
    p.identity_key = p.column = "gr_range";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.gr_range); };
    // The range the measurement really uses: at most L/3 (engine::Measurement).
    p.stored = [](const RunSpec& s) {
      return ParameterValue(std::min(s.measurement.gr_range,
                                     s.scene.box / (3.0 * s.scene.max_radius()) * (1.0 - 1e-9)));
    };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.gr_range = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("gr_bin_width", "--gr-bin-width", 0.01, zero_open, std::nullopt,
                                 "a", "bin width of g(r)");
    p.identity_key = p.column = "gr_bin_width";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.gr_bin_width); };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.measurement.gr_bin_width); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.gr_bin_width = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p =
        real_parameter("g0_fit_width", "--g0-fit-width", 0.1, zero_open, std::nullopt, "a",
                       "w: g0_fit, the fixed-window estimate beside g0, from a linear fit "
                       "over [2a, 2a + w], w in [gr_bin_width, gr_range - 2) (g0 itself "
                       "follows the contact peak; physics.md §6)");
    p.identity_key = p.column = "g0_fit_width";
    p.state_neutral = true;
    p.identity_text = [](const RunSpec& s) { return when_gr(s, s.measurement.g0_fit_width); };
    p.stored = [](const RunSpec& s) { return ParameterValue(s.measurement.g0_fit_width); };
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.g0_fit_width = real(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("profile_bin_width", "--profile-bin-width", 5.0, zero_open,
                                 std::nullopt, "a", "bin width of the profiles across y (<= box)");
    stored_as(p, "profile_bin_width",
              [](const RunSpec& s) { return s.measurement.profile_bin_width; });
    p.state_neutral = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.spec.measurement.profile_bin_width = real(v);
    };
    r.push_back(std::move(p));
  }

  // --- execution: not part of the identity (checkpoints are exact) ---
  {
    Parameter p =
        count_parameter("checkpoint_every", "--checkpoint-every", 0, 0, "steps",
                        "checkpoint at least every this many steps (0: by wall clock only)");
    p.needs_store = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) {
      run.checkpoint_every_steps = count(v);
    };
    r.push_back(std::move(p));
  }
  {
    Parameter p = real_parameter("checkpoint_seconds", "--checkpoint-seconds", 600.0, zero_closed,
                                 std::nullopt, "s",
                                 "checkpoint at least every this many seconds of wall clock (0: "
                                 "by step count only)");
    p.needs_store = true;
    p.apply = [](ResolvedRun& run, const ParameterValue& v) { run.checkpoint_seconds = real(v); };
    r.push_back(std::move(p));
  }
}

}  // namespace spinshear::schema::entries

#include "spinshear/runner/execute_run.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <optional>

#include "spinshear/engine/checkpoint.hpp"
#include "spinshear/engine/protocol.hpp"
#include "spinshear/runner/run_row.hpp"
#include "spinshear/runner/snapshot_recorder.hpp"
#include "spinshear/runner/start_simulation.hpp"
#include "spinshear/schema/checksum.hpp"
#include "spinshear/schema/numbers.hpp"
#include "spinshear/schema/record_queue.hpp"
#include "spinshear/schema/run_store.hpp"
#include "spinshear/schema/snapshot_store.hpp"

namespace spinshear::runner {

using namespace schema;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// User + system CPU time of this process, every thread included (the engine's worker threads
// too). A run's process is its own (run-one), so differences of this are the run's CPU cost; it
// does not grow when other work shares the machine, as the wall clock does.
double process_cpu_seconds() {
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Only what is recorded is computed: no g(r) evaluations unless g(r) is recorded.
engine::RunProtocol protocol_of(const RunSpec& spec) {
  engine::RunProtocol protocol = spec.protocol;
  if (!spec.record.pair_distribution) protocol.gr_interval = 0;
  return protocol;
}

// The window of a run: fixed (measure_steps) or targeted (from measure_steps in chunks up to
// the cap), where it starts (after `warmup` steps: an auto warm-up's moves on as windows drift)
// and where the chunk the simulation stands in ends.
struct Window {
  const RunSpec& spec;
  std::uint64_t warmup;
  std::uint64_t measured(const engine::Simulation& sim) const {
    const std::uint64_t step = sim.step_count(), start = warmup;
    return step > start ? step - start : 0;
  }
  std::uint64_t total() const { return warmup + cap(); }
  std::uint64_t cap() const {
    return spec.target.active() ? spec.target.max_measure_steps : spec.protocol.measure_steps;
  }
  /// True at a point where the window may end and does: the fixed length, the cap, or a chunk
  /// boundary at which every target is met (`met` is set for a targeted window).
  bool ends(const engine::Simulation& sim, const engine::Measurement& measurement,
            std::optional<bool>& met) const {
    if (sim.step_count() < warmup) return false;
    const std::uint64_t done = measured(sim), minimum = spec.protocol.measure_steps;
    if (!spec.target.active()) return done >= minimum;
    if (done < minimum) return false;
    const std::uint64_t chunk = target_chunk_steps(minimum, spec.protocol.sample_interval);
    if (done < cap() && (done - minimum) % chunk != 0) return false;
    met = all_met(target_progress(measurement, spec.target.relative_error));
    return *met || done >= cap();
  }
  /// The protocol up to the end of the current chunk.
  engine::RunProtocol protocol(const engine::Simulation& sim) const {
    engine::RunProtocol protocol = protocol_of(spec);
    protocol.warmup_steps = warmup;
    if (spec.target.active())
      protocol.measure_steps = next_check_steps(measured(sim), spec.protocol.measure_steps, cap(),
                                                spec.protocol.sample_interval);
    return protocol;
  }
  /// An auto warm-up (physics.md §13) at the end of a window: the drift of σ_+, p or T_t that
  /// makes the window warm-up, in words; nullopt when the window stays (they pass, or the
  /// next window would start beyond the cap).
  std::optional<std::string> drifts(const engine::Simulation& sim,
                                    const engine::Measurement& measurement) const {
    if (!spec.auto_warmup.active || sim.step_count() > spec.auto_warmup.max_warmup_steps)
      return std::nullopt;
    const engine::Summary summary = measurement.summary();
    std::string drifting;
    using O = engine::Observable;
    for (const O o : engine::kSteadyStateObservables) {
      const engine::DriftTest& d = summary[o].drift;
      if (d.stationary && !*d.stationary)
        drifting +=
            fmt::format("{}{} (z = {:.2g})", drifting.empty() ? "" : ", ", engine::name(o), d.z);
    }
    if (drifting.empty()) return std::nullopt;
    return drifting;
  }
};

engine::RunHooks progress_hooks(const ExecuteOptions& options, const Window& window,
                                std::uint64_t first_step, const engine::Measurement& measurement) {
  engine::RunHooks hooks;
  hooks.progress_interval = 1000;
  // The caller ends tracking: the final state is saved with its open collisions first.
  hooks.end_tracking = false;
  if (options.on_progress)
    hooks.on_progress = [on_progress = options.on_progress, &window, first_step,
                         &measurement](std::uint64_t step) {
      const RunSpec& spec = window.spec;
      RunProgress p{step, window.total(), first_step, {}};
      if (spec.target.active() && step > window.warmup)
        p.target = target_progress(measurement, spec.target.relative_error);
      on_progress(p);
    };
  return hooks;
}

std::string restart_notice(const RunSpec& spec, const Window& window, const std::string& drift) {
  const double strain_per_step = spec.scene.gamma_dot * spec.scene.dt;
  return fmt::format(
      "warmup_strain = auto: the window drifts in {}, so it becomes warm-up; the next window "
      "starts at strain {:.4g} (cap {:.4g})",
      drift, static_cast<double>(window.warmup) * strain_per_step,
      static_cast<double>(spec.auto_warmup.max_warmup_steps) * strain_per_step);
}

void finish_result(RunResult& result, const engine::Simulation& sim, std::uint64_t first_step,
                   Clock::time_point start) {
  result.particles = sim.size();
  result.steps = sim.step_count();
  result.session_steps = result.steps - first_step;
  result.session_seconds = seconds_since(start);
  result.particle_steps_per_second = result.session_seconds > 0
                                         ? static_cast<double>(result.session_steps) *
                                               static_cast<double>(result.particles) /
                                               result.session_seconds
                                         : 0.0;
  result.neighbour_builds = sim.neighbour_list().builds();
}

// The sink a checkpoint that was tracking collisions is restored with, before the store is open
// to write: the collisions still going reach the record queue made afterwards.
struct ForwardedCollisions final : engine::CollisionSink {
  engine::CollisionSink* target = nullptr;
  bool books = true;  ///< record.collision_books, which the engine asks when it restores
  void on_collision(const engine::CollisionRecord& record) override {
    target->on_collision(record);
  }
  bool energy_books() const override { return books; }
};

// The run a store resumes, restored before the run's row or any of its records changes: its
// checkpoint must prove intact (the engine checks the bytes and every field) and its engine
// state must stand at the step the checkpoint's row names, inside the run's window. A damaged
// checkpoint is refused with the store left exactly as it was.
struct Resumed {
  StoredCheckpoint checkpoint;
  std::optional<engine::Simulation> sim;
  std::optional<engine::Measurement> measurement;
};

// The run a store holds in place of the one asked for: the same run with its collisions' energy
// books (RunSpec::booked), which serves a run without them; else the run asked for.
RunSpec served_by(Store& store, const RunSpec& asked) {
  const std::optional<RunSpec> twin = asked.booked();
  if (!twin) return asked;
  const std::vector<StoredRun> runs = stored_runs(store);
  if (runs.size() == 1 && (runs[0].run_id == twin->id() || runs[0].run_id == twin->legacy_id()))
    return *twin;
  return asked;
}

// True when the run resumes: `resumed` then holds its checkpoint and the simulation restored
// from it, in place (a restored simulation is never moved).
bool restore_checked(Store& store, const RunSpec& spec, const std::filesystem::path& path,
                     ForwardedCollisions& collisions, Resumed& resumed) {
  const std::vector<StoredRun> runs = stored_runs(store);
  // Another run, or none: the writer says what is wrong, or starts the run.
  if (runs.size() != 1 || (runs[0].run_id != spec.id() && runs[0].run_id != spec.legacy_id()))
    return false;
  if (runs[0].complete() && window_verdict(store, runs[0].run, spec).satisfied)
    return false;  // nothing to run
  std::optional<StoredCheckpoint> checkpoint = read_checkpoint(store, runs[0].run);
  if (!checkpoint) return false;
  const std::string damaged =
      "; the run is left as it was: restore the store from a copy, or delete it to start the "
      "run over";
  // The bytes first: a flipped bit anywhere (a position, a count) is caught here, before the
  // engine reads a field of them.
  if (!checkpoint->intact())
    throw StoreError(path, "cannot resume from the checkpoint at step " +
                               std::to_string(checkpoint->step) +
                               ", it is damaged: its engine state does not have the CRC-32C "
                               "checksum stored with it (" +
                               fmt::format("{:08x} stored, {:08x} now", *checkpoint->checksum,
                                           schema::crc32c(checkpoint->engine_state)) +
                               ")" + damaged);
  try {
    resumed.sim.emplace(start_simulation(spec));
  } catch (const std::exception&) {
    resumed.sim.reset();
    return false;  // the writer marks the run failed with the same error
  }
  resumed.measurement.emplace(*resumed.sim, spec.measurement);
  try {
    engine::restore_checkpoint(checkpoint->engine_state, *resumed.sim, *resumed.measurement,
                               &collisions);
  } catch (const engine::CheckpointError& e) {
    throw StoreError(path, "cannot resume from the checkpoint at step " +
                               std::to_string(checkpoint->step) + ", it is damaged: " + e.what() +
                               damaged);
  }
  const std::uint64_t step = resumed.sim->step_count();
  // An auto warm-up moves on by windows up to its cap: the last step is at most a window past it.
  const Window window{spec, spec.protocol.warmup_steps};
  const std::uint64_t last = spec.auto_warmup.active ? std::max(spec.protocol.warmup_steps,
                                                                spec.auto_warmup.max_warmup_steps) +
                                                           2 * window.cap()
                                                     : window.total();
  if (step != checkpoint->step)
    throw StoreError(path, "cannot resume: the checkpoint's engine state stands at step " +
                               std::to_string(step) + ", but its row in checkpoints at step " +
                               std::to_string(checkpoint->step) + ": the checkpoint is damaged" +
                               damaged);
  if (step > last)
    throw StoreError(path, "cannot resume: the checkpoint stands at step " + std::to_string(step) +
                               ", beyond the run's last step " + std::to_string(last) +
                               " (warm-up and window): the checkpoint is damaged" + damaged);
  resumed.checkpoint = std::move(*checkpoint);
  return true;
}

}  // namespace

RunResult simulate(const RunSpec& spec, const ExecuteOptions& options) {
  validate(spec);
  if (spec.record.collisions || spec.record.samples || spec.snapshot_every > 0)
    throw engine::SceneError("record",
                             "recording collisions, samples or snapshots needs a store "
                             "to write them to: give --db FILE");
  const auto start = Clock::now();
  engine::Simulation sim = start_simulation(spec);
  engine::Measurement measurement(sim, spec.measurement);
  Window window{spec, spec.protocol.warmup_steps};
  engine::RunHooks hooks = progress_hooks(options, window, 0, measurement);
  // Without a store there is nothing to save: a stop request ends the run at the next sample.
  bool stop = false;
  if (options.stop_requested)
    hooks.should_pause = [&](std::uint64_t) {
      stop = options.stop_requested();
      return stop;
    };
  RunResult result;
  for (;;) {
    while (!window.ends(sim, measurement, result.target_met)) {
      engine::run_protocol(sim, measurement, window.protocol(sim), hooks);
      if (stop) {
        result.outcome = RunOutcome::interrupted;
        result.run_id = spec.id();
        finish_result(result, sim, 0, start);
        result.wall_seconds = result.session_seconds;
        return result;
      }
    }
    const std::optional<std::string> drift = window.drifts(sim, measurement);
    if (!drift) break;
    window.warmup = sim.step_count();
    measurement = engine::Measurement(sim, spec.measurement);
    ++result.windows_restarted;
    if (options.on_notice) options.on_notice(restart_notice(spec, window, *drift));
  }
  result.warmup_steps = window.warmup;
  result.run_id = spec.id();
  result.measured_steps = window.measured(sim);
  result.summary = measurement.summary();
  finish_result(result, sim, 0, start);
  result.wall_seconds = result.session_seconds;
  return result;
}

RunResult execute_run(const RunSpec& asked, const std::filesystem::path& path,
                      const ExecuteOptions& options) {
  validate(asked);  // before the file is touched
  const auto start = Clock::now();
  const double cpu_start = process_cpu_seconds();
  auto notice = [&options](const std::string& text) {
    if (options.on_notice) options.on_notice(text);
  };
  // The checkpoint proves intact before the store is opened for writing (which alone changes
  // its header): read through a connection of its own, and restored into the simulation the run
  // then goes on in.
  std::optional<Store> reader;
  if (std::error_code ec; std::filesystem::is_regular_file(path, ec)) {
    try {
      reader.emplace(path, StoreOptions{.read_only = true, .create = false});
    } catch (const StoreError&) {
      // Not a store that can be read (empty, foreign, newer): opening it to write says why.
    }
  }
  const RunSpec spec = reader ? served_by(*reader, asked) : asked;
  if (spec.record.collision_books != asked.record.collision_books)
    notice("run " + asked.id() + " in " + path.string() +
           " is stored with its collisions' energy books (record.collision_books, on by default "
           "before): it goes on with them, as run " +
           spec.id());
  ForwardedCollisions collisions;
  collisions.books = spec.record.collision_books;
  Resumed restored;
  const bool resumed = reader && restore_checked(*reader, spec, path, collisions, restored);
  reader.reset();
  Store store(path, options_for_run_store(path, options.store));  // an archive is read back
  if (resumed) {
    const std::vector<StoredRun> runs = stored_runs(store);
    const std::optional<StoredCheckpoint> now =
        runs.size() == 1 ? read_checkpoint(store, runs[0].run) : std::nullopt;
    if (!now || now->step != restored.checkpoint.step ||
        now->engine_state != restored.checkpoint.engine_state)
      throw StoreError(path,
                       "another process wrote the store while this one opened it: run the same "
                       "command again");
  }
  RunWriter writer(store, run_row(spec));
  RunResult result;
  result.run_id = spec.id();
  auto count_rows = [&](const char* table) {
    if (std::string_view(table) == "collisions")
      return collision_range(store, writer.run()).collisions;
    Statement s = store.prepare(std::string("SELECT count(*) FROM ") + table + " WHERE run = ?");
    s.bind(1, writer.run());
    return s.step() ? static_cast<std::uint64_t>(s.column_int(0)) : 0;
  };

  bool growing = false;
  if (writer.stored().complete()) {
    const StoredRun& stored = writer.stored();
    const WindowVerdict verdict = window_verdict(store, stored.run, spec);
    if (!verdict.satisfied) {
      if (!verdict.can_grow)
        throw StoreError(path, "holds the complete run " + stored.run_id + " (" + verdict.reason +
                                   ") without the final state it would grow from (made by an "
                                   "older spinshear, or its state was removed): delete the file "
                                   "to redo the run");
      writer.reopen_to_grow();
      growing = true;
      notice("growing run " + result.run_id + " in " + path.string() + " from its final state (" +
             verdict.reason + ")");
    } else {
      result.outcome = RunOutcome::already_complete;
      result.summary = load_summary(store, stored.run);
      result.particles = stored.particles;
      result.steps = stored.steps;
      result.measured_steps = verdict.measured_steps;
      result.wall_seconds = stored.wall_seconds;
      result.cpu_seconds = stored.cpu_seconds;
      result.particle_steps_per_second = stored.particle_steps_per_second;
      result.neighbour_builds = stored.neighbour_builds;
      result.collisions = count_rows("collisions");
      result.samples = count_rows("samples");
      result.warmup_steps = stored.warmup_steps;
      result.session_seconds = seconds_since(start);
      if (spec.target.active())
        result.target_met = all_met(target_progress(result.summary, spec.target.relative_error));
      notice(path.string() + " already holds the complete run " + result.run_id + " (finished " +
             stored.finished_at + "; " + verdict.reason + "): nothing to run");
      return result;
    }
  }

  // Placing the disks can fail (a packing too dense for its box): the run is then failed too.
  // A resumed run goes on in the simulation its checkpoint was restored into (never moved:
  // nothing of a restored state is copied).
  std::optional<engine::Simulation> started;
  std::optional<engine::Measurement> started_measurement;
  if (!resumed) {
    try {
      started.emplace(start_simulation(spec));
    } catch (const engine::SceneError& e) {
      writer.mark_failed("invalid " + e.key() + ": " + e.what());  // as the CLI says it
      throw;
    } catch (const std::exception& e) {
      writer.mark_failed(e.what());
      throw;
    }
    started_measurement.emplace(*started, spec.measurement);
  }
  engine::Simulation& sim = resumed ? *restored.sim : *started;
  engine::Measurement& measurement = resumed ? *restored.measurement : *started_measurement;
  const std::optional<StoredCheckpoint> checkpoint =
      resumed ? std::optional<StoredCheckpoint>(std::move(restored.checkpoint)) : std::nullopt;
  writer.discard_after(checkpoint);
  // From here on the store is written by the queue's thread, the records as they come and each
  // checkpoint after them; this thread touches the store only after draining the queue.
  RecordQueue queue(writer);
  queue.set_energy_books(spec.record.collision_books);
  collisions.target = &queue;
  if (checkpoint) {
    result.resumed_from_step = checkpoint->step;
    if (!growing)
      notice("resuming run " + result.run_id + " in " + path.string() +
             " from its checkpoint at step " + std::to_string(checkpoint->step) + " (saved " +
             checkpoint->saved_at + ")");
  }

  result.setup_seconds = seconds_since(start);
  // An auto warm-up's current one is the store's (it moves on as windows drift).
  Window window{
      spec, spec.auto_warmup.active ? writer.stored().warmup_steps : spec.protocol.warmup_steps};
  const double committed_seconds = writer.stored().wall_seconds;
  const double committed_cpu_seconds = writer.stored().cpu_seconds;
  const std::uint64_t first_step = sim.step_count();
  std::uint64_t last_checkpoint_step = first_step;
  auto last_checkpoint_time = Clock::now();
  bool stop = false;
  SnapshotRecorder snapshots(store, writer.run(), spec.snapshot_every, sim, checkpoint.has_value());
  // The end of the shorter window is a sample boundary the run made in one go pauses at: the
  // frame due there (a multiple of the interval since the boundary before) is taken now.
  const std::uint64_t every = spec.snapshot_every, interval = spec.protocol.sample_interval;
  if (growing && every > 0 && sim.step_count() >= spec.protocol.warmup_steps + interval &&
      (sim.step_count() - spec.protocol.warmup_steps) % interval == 0 &&
      sim.step_count() % every < interval)
    write_frame(store, writer.run(), frame_of(sim));
  engine::RunHooks hooks = progress_hooks(options, window, first_step, measurement);
  if (spec.record.collisions) hooks.collisions = &queue;
  if (spec.record.samples) hooks.on_sample = [&queue](const engine::Sample& s) { queue.add(s); };
  hooks.should_pause = [&](std::uint64_t step) {
    snapshots.at_boundary(sim, &queue);
    if (options.stop_requested && options.stop_requested()) {
      stop = true;
      return true;
    }
    return (options.checkpoint_every_steps > 0 &&
            step - last_checkpoint_step >= options.checkpoint_every_steps) ||
           queue.records_since_checkpoint() >= options.max_buffered_records ||
           (options.checkpoint_seconds > 0 &&
            seconds_since(last_checkpoint_time) >= options.checkpoint_seconds);
  };
  auto progress = [&] {
    return Progress{sim.step_count(), committed_seconds + seconds_since(start),
                    sim.neighbour_list().builds(),
                    committed_cpu_seconds + process_cpu_seconds() - cpu_start};
  };

  try {
    for (;;) {
      if (window.ends(sim, measurement, result.target_met)) {
        if (const std::optional<std::string> drift = window.drifts(sim, measurement)) {
          // The window becomes warm-up: its records go, a fresh measurement starts here, and
          // the window's start, the records' removal and the state are committed together.
          if (sim.tracking()) sim.stop_tracking();
          queue.drain();  // the store is this thread's until it queues again
          window.warmup = sim.step_count();
          measurement = engine::Measurement(sim, spec.measurement);
          writer.commit_window_restart(queue.pending(), engine::save_checkpoint(sim, measurement),
                                       progress(), window.warmup);
          last_checkpoint_step = sim.step_count();
          last_checkpoint_time = Clock::now();
          ++result.windows_restarted;
          notice(restart_notice(spec, window, *drift));
          continue;
        }
        // The final state, with the collisions still open, is what a longer window continues
        // from; then the window's end closes them (complete = 0) and the run completes.
        queue.checkpoint(engine::save_checkpoint(sim, measurement), progress(), RunStatus::running,
                         true);
        if (sim.tracking()) sim.stop_tracking();
        queue.drain();
        snapshots.at_end(sim);
        result.measured_steps = window.measured(sim);
        writer.commit_completion(queue.pending(), measurement, progress(), result.measured_steps,
                                 result.target_met);
        result.outcome = RunOutcome::completed;
        result.summary = measurement.summary();
        break;
      }
      if (engine::run_protocol(sim, measurement, window.protocol(sim), hooks)) continue;
      // A run that stops waits for its checkpoint; one that goes on leaves it to the writer.
      queue.checkpoint(engine::save_checkpoint(sim, measurement), progress(),
                       stop ? RunStatus::interrupted : RunStatus::running, stop);
      last_checkpoint_step = sim.step_count();
      last_checkpoint_time = Clock::now();
      if (stop) {  // the caller says so, once (simulate, run-one)
        result.outcome = RunOutcome::interrupted;
        break;
      }
    }
  } catch (const std::exception& e) {
    // What was checkpointed before the failure is committed (the writer works through its
    // queue); the records after the last checkpoint are deleted (abandon).
    try {
      queue.drain();
    } catch (const std::exception&) {  // a failed write: the writer abandoned them already
    }
    queue.stop();
    writer.abandon();
    writer.mark_failed(e.what());
    throw;
  }
  queue.stop();  // its copy of the log ends before the store is compacted or closed
  finish_result(result, sim, first_step, start);
  result.warmup_steps = window.warmup;
  const Progress last = progress();
  result.wall_seconds = last.wall_seconds;
  result.cpu_seconds = last.cpu_seconds;
  result.collisions = count_rows("collisions");
  result.samples = count_rows("samples");
  result.checkpoints = writer.commits() - (result.outcome == RunOutcome::completed ? 2 : 0);
  // Last: the connection then stays on the file it replaced, and nothing more is written.
  if (result.outcome == RunOutcome::completed && options.compact_store) {
    const schema::CompactOutcome compact = schema::compact_run_store(store);
    result.compacted = compact.compacted;
    if (compact.compacted)
      notice(fmt::format("compacted {}: {} to {} in {:.1f} s", path.string(),
                         schema::memory_text(static_cast<double>(compact.compacted->bytes_before)),
                         schema::memory_text(static_cast<double>(compact.compacted->bytes_after)),
                         compact.compacted->seconds));
    else if (!compact.skipped.empty())
      notice("left " + path.string() + " as it was: " + compact.skipped);
  }
  return result;
}

}  // namespace spinshear::runner

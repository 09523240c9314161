// Threads inside a run: the threaded step gathers each particle's forces in the serial loop's
// order, so trajectories, samples, collision records and their order are bitwise the same
// for every thread count, also across a checkpoint taken on 2 threads and restored on 1.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "spinshear/engine/checkpoint.hpp"
#include "spinshear/engine/protocol.hpp"
#include "support/engine_records.hpp"

namespace spinshear::engine {
namespace {

using test_support::Recorder;
using test_support::same_bits;

struct Outcome {
  Particles particles;
  std::vector<Sample> samples;
  std::vector<CollisionRecord> records;
};

// Sheared, torqued, tracked; the window starts after 1500 steps and lasts 3000. With
// `pause_at` the run stops there, is checkpointed and continues in a new simulation on
// `resume_threads` threads.
Outcome run(const Scene& s, unsigned threads, std::uint64_t pause_at = 0,
            unsigned resume_threads = 1) {
  RunProtocol protocol;
  protocol.warmup_steps = 1500;
  protocol.measure_steps = 3000;
  protocol.sample_interval = 25;
  protocol.gr_interval = 4;
  Outcome out;
  Recorder recorder;
  RunHooks hooks;
  hooks.collisions = &recorder;
  hooks.on_sample = [&out](const Sample& sample) { out.samples.push_back(sample); };
  if (pause_at > 0)
    hooks.should_pause = [pause_at](std::uint64_t step) { return step >= pause_at; };
  NumericalOptions options;
  options.threads = threads;
  options.particles_per_thread = 1;  // the threaded path even in this small box
  Simulation sim(s, options);
  Measurement measurement(sim);
  if (run_protocol(sim, measurement, protocol, hooks)) {
    out.particles = sim.particles();
    out.records = recorder.records;
    return out;
  }
  const std::vector<std::uint8_t> bytes = save_checkpoint(sim, measurement);
  options.threads = resume_threads;
  Simulation resumed(s, options);
  Measurement resumed_measurement(resumed);
  restore_checkpoint(bytes, resumed, resumed_measurement, &recorder);
  hooks.should_pause = nullptr;
  EXPECT_TRUE(run_protocol(resumed, resumed_measurement, protocol, hooks));
  out.particles = resumed.particles();
  out.records = recorder.records;
  return out;
}

void expect_identical(const Outcome& a, const Outcome& b, const char* what) {
  for (auto field : Particles::kFields)
    EXPECT_TRUE(same_bits(a.particles.*field, b.particles.*field)) << what;
  ASSERT_EQ(a.samples.size(), b.samples.size()) << what;
  for (std::size_t k = 0; k < a.samples.size(); ++k)
    EXPECT_TRUE(same_bits(a.samples[k].values.data(), b.samples[k].values.data(),
                          sizeof(a.samples[k].values)))
        << what << " sample " << k;
  ASSERT_EQ(a.records.size(), b.records.size()) << what;
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const CollisionRecord &r = a.records[k], &q = b.records[k];
    EXPECT_TRUE(r.i == q.i && r.j == q.j && r.first_step == q.first_step &&
                r.last_step == q.last_step && r.interference == q.interference &&
                r.complete == q.complete && same_bits(&r.pre, &q.pre, sizeof r.pre) &&
                same_bits(&r.post, &q.post, sizeof r.post) &&
                same_bits(&r.max_overlap, &q.max_overlap, sizeof r.max_overlap) &&
                same_bits(&r.friction_work, &q.friction_work, sizeof(double)) &&
                same_bits(&r.normal_work, &q.normal_work, sizeof(double)) &&
                same_bits(&r.spring_energy, &q.spring_energy, sizeof(double)))
        << what << " record " << k;
  }
}

Scene sheared_torqued(double restitution = 1.0) {
  Scene s;
  s.nu = 0.7;
  s.box = 16.0;
  s.mu = 0.3;
  s.gamma_dot = 5e-3;
  s.tau = 1e-5;
  s.seed = 42;
  s.restitution = restitution;
  return s;
}

// Disks of two sizes with the tangential spring (its memory carried by each thread's pairs),
// and Hertz with its dashpot over lognormal sizes.
Scene sized(const char* normal, const char* sizes, double restitution) {
  Scene s = sheared_torqued(restitution);
  s.normal = normal;
  s.tangential = "spring";
  s.sizes = size_distribution_from_string(sizes);
  s.box = 20.0;
  return s;
}

TEST(Threads, OneTwoAndThreeThreadsGiveTheSameBits) {
  for (const Scene& s : {sheared_torqued(), sheared_torqued(0.8),
                         sized("hooke", "bidisperse,ratio=1.4,fraction=0.5", 0.8),
                         sized("hertz", "lognormal,sigma=0.2", 0.7)}) {
    const Outcome one = run(s, 1);
    ASSERT_GT(one.records.size(), 50u);
    expect_identical(one, run(s, 2), "2 threads");
    expect_identical(one, run(s, 3), "3 threads");
  }
}

TEST(Threads, CheckpointOnTwoThreadsRestoredOnOne) {
  for (const Scene& s :
       {sheared_torqued(), sized("hooke", "bidisperse,ratio=1.4,fraction=0.5", 0.8)}) {
    const Outcome one = run(s, 1);
    expect_identical(one, run(s, 2, 2800, 1), "2 threads, then 1 after the checkpoint");
    expect_identical(one, run(s, 1, 2800, 3), "1 thread, then 3 after the checkpoint");
  }
}

TEST(Threads, UnshearedFrictionlessSceneToo) {
  Scene s = sheared_torqued();
  s.gamma_dot = 0.0;
  s.tau = 0.0;
  s.mu = 0.0;
  s.velocity_noise = 0.01;
  expect_identical(run(s, 1), run(s, 2), "2 threads");
}

TEST(Threads, ZeroThreadsIsRefused) {
  NumericalOptions options;
  options.threads = 0;
  EXPECT_THROW(Simulation(sheared_torqued(), options), std::invalid_argument);
}

}  // namespace
}  // namespace spinshear::engine

// A window sample's structure computed on a thread beside the steps (protocol.cpp) gives the
// same bits as in line: every sample, g(r), the contact ladder and the whole measured state,
// through pauses, for disks of one size and of two; and the thread's own contract.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <vector>

#include "sample_worker.hpp"
#include "spinshear/engine/checkpoint.hpp"
#include "spinshear/engine/protocol.hpp"

namespace spinshear::engine {
namespace {

using StructureThread = RunProtocol::StructureThread;

struct Outcome {
  std::vector<Sample> samples;
  std::vector<std::uint8_t> state;  // save_checkpoint: the simulation and the measurement
  std::uint64_t runs = 0;
};

// The protocol to its end, paused every `pause` steps of the window as a checkpointing runner
// would, with the structure where `where` says.
Outcome run(const Scene& scene, StructureThread where, std::uint64_t pause) {
  Simulation sim(scene);
  Measurement measurement(sim);
  RunProtocol protocol;
  protocol.warmup_steps = 300;
  protocol.measure_steps = 2000;
  protocol.sample_interval = 10;
  protocol.gr_interval = 3;
  protocol.structure_thread = where;
  Outcome outcome;
  RunHooks hooks;
  hooks.on_sample = [&](const Sample& s) { outcome.samples.push_back(s); };
  hooks.should_pause = [&](std::uint64_t step) { return step % pause == 0; };
  do ++outcome.runs;
  while (!run_protocol(sim, measurement, protocol, hooks));
  outcome.state = save_checkpoint(sim, measurement);
  return outcome;
}

void expect_same(const Outcome& beside, const Outcome& in_line) {
  EXPECT_GT(beside.runs, 3u);
  EXPECT_EQ(beside.runs, in_line.runs);
  ASSERT_EQ(beside.samples.size(), 200u);
  ASSERT_EQ(beside.samples.size(), in_line.samples.size());
  for (std::size_t k = 0; k < beside.samples.size(); ++k) {
    const Sample &a = beside.samples[k], &b = in_line.samples[k];
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(std::memcmp(a.values.data(), b.values.data(), sizeof(a.values)), 0) << "sample " << k;
    EXPECT_GT(a[Observable::psi6_local], 0.0) << "sample " << k << " has its structure";
  }
  EXPECT_TRUE(beside.state == in_line.state) << "the measured states differ";
}

TEST(SampleBeside, GivesTheSameBitsAsInLine) {
  const Scene dense{.nu = 0.75, .mu = 0.3, .gamma_dot = 5e-3, .box = 24.0, .seed = 5};
  expect_same(run(dense, StructureThread::beside, 700), run(dense, StructureThread::in_line, 700));
}

TEST(SampleBeside, GivesTheSameBitsAsInLineForDisksOfTwoSizes) {
  Scene two{.nu = 0.7, .mu = 0.4, .gamma_dot = 5e-3, .box = 24.0, .seed = 9};
  two.sizes = size_distribution_from_string("bidisperse,ratio=1.4,fraction=0.5");
  expect_same(run(two, StructureThread::beside, 550), run(two, StructureThread::in_line, 550));
}

TEST(SampleWorker, RunsJobsInTurnAndRethrowsWhatOneThrew) {
  std::vector<int> done;
  {
    SampleWorker worker;
    worker.start([&] { done.push_back(1); });
    worker.start([&] { throw std::runtime_error("job failed"); });
    EXPECT_THROW(worker.wait(), std::runtime_error);
    worker.wait();  // the error was handed over once
    worker.start([&] { done.push_back(2); });
    worker.start([&] { done.push_back(3); });  // left running: the destructor finishes it
  }
  EXPECT_EQ(done, (std::vector<int>{1, 2, 3}));
}

}  // namespace
}  // namespace spinshear::engine

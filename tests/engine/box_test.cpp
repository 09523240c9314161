#include "spinshear/engine/box.hpp"

#include <gtest/gtest.h>
#include <quadmath.h>

namespace spinshear::engine {
namespace {

// Reference Δ = L frac(step γ̇ Δt) in quad precision: the product γ̇ Δt of two doubles is
// exact in 113 bits, so this is exact at double resolution for any step we use.
double reference_offset(double length, double gamma_dot, double dt, std::uint64_t step) {
  const __float128 strain =
      static_cast<__float128>(step) * (static_cast<__float128>(gamma_dot) * dt);
  return static_cast<double>((strain - floorq(strain)) * length);
}

TEST(LeesEdwardsBox, OffsetStaysExactOverManySteps) {
  const LeesEdwardsBox box(200.0, 1e-3, 0.01);
  for (std::uint64_t step : {0ull, 1ull, 99'999ull, 100'000ull, 100'001ull, 123'456'789ull,
                             1'000'000'000ull, 1'000'000'007ull, 9'999'999'999ull}) {
    EXPECT_NEAR(box.offset(step), reference_offset(200.0, 1e-3, 0.01, step), 1e-9)
        << "step " << step;
    EXPECT_GE(box.offset(step), 0.0);
    EXPECT_LT(box.offset(step), 200.0);
  }
}

TEST(LeesEdwardsBox, OffsetOfAnExactBinaryRateIsExact) {
  // γ̇ Δt = 2^-17: Δ/L = frac(step / 2^17) exactly.
  const LeesEdwardsBox box(64.0, 0x1p-10, 0x1p-7);
  for (std::uint64_t step :
       {1ull, 131'071ull, 131'072ull, 131'073ull, 100'000'000ull, 1'000'000'000ull}) {
    const double exact = 64.0 * static_cast<double>(step % 131'072ull) / 131'072.0;
    EXPECT_EQ(box.offset(step), exact) << "step " << step;
  }
}

TEST(LeesEdwardsBox, MinimumImageAcrossTheShearedBoundary) {
  const LeesEdwardsBox box(10.0, 0.1, 0.01);
  const double delta = 3.0;
  // j just above the top image: seen at y − L, x − Δ, moving −γ̇L relative.
  const Separation above = box.minimum_image(1.0, 9.0, delta);
  EXPECT_DOUBLE_EQ(above.dy, -1.0);
  EXPECT_DOUBLE_EQ(above.dx, -2.0);
  EXPECT_DOUBLE_EQ(above.dvx, -1.0);
  const Separation below = box.minimum_image(1.0, -9.0, delta);
  EXPECT_DOUBLE_EQ(below.dy, 1.0);
  EXPECT_DOUBLE_EQ(below.dx, 4.0);
  EXPECT_DOUBLE_EQ(below.dvx, 1.0);
  // dx is wrapped into [−L/2, L/2] after the shift.
  const Separation wrapped = box.minimum_image(-4.0, 9.0, 7.0);
  EXPECT_DOUBLE_EQ(wrapped.dx, -1.0);
}

TEST(LeesEdwardsBox, StrainAndTimeDeriveFromTheStep) {
  const LeesEdwardsBox box(200.0, 1e-3, 0.01);
  EXPECT_NEAR(box.strain(10'000'000), 100.0, 1e-12);
  EXPECT_NEAR(box.time(10'000'000), 100'000.0, 1e-9);
  // 1e7 steps: the final offset equals the closed form (γ̇ L t) mod L.
  EXPECT_NEAR(box.offset(10'000'000), std::fmod(1e-3 * 200.0 * 100'000.0, 200.0), 1e-9);
}

}  // namespace
}  // namespace spinshear::engine

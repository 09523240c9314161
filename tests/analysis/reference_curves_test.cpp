// Reference curves of the collision statistics (physics.md §8).
#include "spinshear/analysis/reference_curves.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "spinshear/engine/random.hpp"

namespace sa = spinshear::analysis;

namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

// ∫_lo^hi f with GSL's adaptive QAGS; fails the test if GSL does not converge.
double integrate(const std::function<double(double)>& f, double lo, double hi) {
  gsl_error_handler_t* previous = gsl_set_error_handler_off();
  gsl_integration_workspace* workspace = gsl_integration_workspace_alloc(1000);
  gsl_function g;
  g.function = [](double x, void* params) {
    return (*static_cast<const std::function<double(double)>*>(params))(x);
  };
  g.params = const_cast<std::function<double(double)>*>(&f);
  double result = 0.0, error = 0.0;
  const int status =
      gsl_integration_qags(&g, lo, hi, 1e-13, 1e-11, 1000, workspace, &result, &error);
  gsl_integration_workspace_free(workspace);
  gsl_set_error_handler(previous);
  EXPECT_EQ(status, GSL_SUCCESS) << gsl_strerror(status);
  return result;
}

}  // namespace

TEST(WaltonBraun, StickingAngleByHand) {
  // β0 = 0, μ = 0.3, e = 1, K = 1/2: tan ϑ0 = (1 + 2) · 0.3 · 2 / 1 = 1.8.
  const sa::WaltonBraunModel model{0.3, 1.0, 0.0, 0.5};
  EXPECT_NEAR(sa::walton_braun_sticking_angle(model), std::atan(1.8), 1e-15);
  EXPECT_NEAR(sa::walton_braun_sticking_angle(model), 1.0636978224, 1e-9);
  // β0 = 0.5: tan ϑ0 = 1.8 / 1.5 = 1.2.
  EXPECT_NEAR(sa::walton_braun_sticking_angle({0.3, 1.0, 0.5, 0.5}), std::atan(1.2), 1e-15);
}

TEST(WaltonBraun, RoughnessIsContinuousAndSlidingAboveTheStickingAngle) {
  const sa::WaltonBraunModel model{0.3, 1.0, 0.0, 0.5};
  const double sticking_angle = std::atan(1.8);
  EXPECT_DOUBLE_EQ(sa::walton_braun_roughness(0.0, model), 0.0);
  EXPECT_DOUBLE_EQ(sa::walton_braun_roughness(0.5, model), 0.0);
  EXPECT_NEAR(sa::walton_braun_roughness(sticking_angle, model), 0.0,
              1e-14);  // the two branches meet
  // ϑ = 1.3: −1 + 3 · 0.3 · 2 · cot 1.3 = −1 + 1.8 · 0.2776156 = −0.5002918.
  EXPECT_NEAR(sa::walton_braun_roughness(1.3, model), -1.0 + 1.8 / std::tan(1.3), 1e-14);
  EXPECT_NEAR(sa::walton_braun_roughness(1.3, model), -0.5002918, 1e-7);
  EXPECT_NEAR(sa::walton_braun_roughness(kHalfPi, model), -1.0, 1e-15);  // grazing: ξ_t kept
}

TEST(WaltonBraun, FrictionlessCollisionsKeepTheTangentialVelocity) {
  const sa::WaltonBraunModel smooth{0.0, 1.0, 0.0, 0.5};
  EXPECT_DOUBLE_EQ(sa::walton_braun_roughness(0.0, smooth), -1.0);
  EXPECT_DOUBLE_EQ(sa::walton_braun_roughness(0.7, smooth), -1.0);
  EXPECT_THROW(sa::walton_braun_roughness(2.0, smooth), std::invalid_argument);
  EXPECT_THROW(sa::walton_braun_sticking_angle({-0.1, 1.0, 0.0, 0.5}), std::invalid_argument);
}

TEST(ImpactAngleDensity, RandomCollisionsWithoutSpinAreNormalised) {
  EXPECT_NEAR(integrate(sa::impact_angle_density_without_spin, 0.0, kHalfPi), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(sa::impact_angle_density_without_spin(0.0), 1.0);
}

TEST(ImpactAngleDensity, SpinModelIsNormalised) {
  for (const double spin_ratio : {0.0, 0.5, -0.5, 0.9}) {
    const double total = integrate(
        [spin_ratio](double t) { return sa::spin_model_impact_angle_density(t, spin_ratio); }, 0.0,
        kHalfPi);
    EXPECT_NEAR(total, 1.0, 1e-9) << "spin ratio " << spin_ratio;
  }
}

TEST(ImpactAngleDensity, SpinModelWithoutSpinIsCosine) {
  for (const double angle : {0.0, 0.3, 0.8, 1.2, 1.5}) {
    EXPECT_NEAR(sa::spin_model_impact_angle_density(angle, 0.0), std::cos(angle), 1e-14) << angle;
  }
}

TEST(ImpactAngleDensity, PrintedSpinModelFormulaIsNotNormalised) {
  // Documents the correction: physics.md §8 prints cos ϑ where the density has cos²ϑ.
  // At ς = 0 the printed P̃ is 1/[2 sec³ϑ cos ϑ] = cos²ϑ/2, so P = cos²ϑ with integral π/4.
  const auto printed_signed = [](double angle) {
    const double t = std::tan(angle);  // tan Θ = tan ϑ at ς = 0
    return 1.0 / (2.0 * (1.0 + t * t) * std::sqrt(1.0 + t * t) * std::cos(angle));
  };
  const double printed_total = integrate(
      [&](double a) { return printed_signed(a) + printed_signed(-a); }, 0.0, kHalfPi - 1e-12);
  EXPECT_NEAR(printed_total, std::numbers::pi / 4.0, 1e-9);
}

TEST(ImpactAngleDensity, ContactAngleInvertsTheSpinModelMap) {
  // tan ϑ = tan Θ − ς / cos Θ with 1/cos Θ = √(1 + tan²Θ).
  for (const double spin_ratio : {-0.6, 0.0, 0.5}) {
    for (const double angle : {-1.4, -0.5, 0.0, 0.2, 1.1}) {
      const double t = sa::spin_model_tan_contact_angle(angle, spin_ratio);
      EXPECT_NEAR(t - spin_ratio * std::sqrt(1.0 + t * t), std::tan(angle), 1e-12)
          << spin_ratio << " " << angle;
    }
  }
  EXPECT_THROW(sa::spin_model_tan_contact_angle(0.1, 1.0), std::invalid_argument);
}

TEST(ImpactAngleDensity, SpinModelMatchesSampledCollisions) {
  // Independent of the density formula: draw b uniform in [−2a, 2a] (sin Θ = b/2a), apply
  // tan ϑ = (sin Θ − ς)/cos Θ, histogram |ϑ| and compare with ∫ P over each bin.
  const double spin_ratio = 0.5;
  const int bins = 15;
  const int samples = 300000;
  std::vector<double> counts(bins, 0.0);
  spinshear::engine::Random random(12345, 7);
  for (int i = 0; i < samples; ++i) {
    const double sin_contact = random.uniform(-1.0, 1.0);
    const double cos_contact = std::sqrt(1.0 - sin_contact * sin_contact);
    const double angle = std::abs(std::atan2(sin_contact - spin_ratio, cos_contact));
    const int k = std::min(bins - 1, static_cast<int>(angle / kHalfPi * bins));
    counts[static_cast<std::size_t>(k)] += 1.0;
  }
  const double width = kHalfPi / bins;
  for (int k = 0; k < bins; ++k) {
    const double probability = integrate(
        [spin_ratio](double t) { return sa::spin_model_impact_angle_density(t, spin_ratio); },
        k * width, (k + 1) * width);
    const double expected = samples * probability;
    const double sigma = std::sqrt(expected * (1.0 - probability));
    EXPECT_NEAR(counts[static_cast<std::size_t>(k)], expected, 4.0 * sigma) << "bin " << k;
  }
}
